"""``python _kill_cli.py ARGS``: ``uq ARGS``, logging the rows of every batch it stores.

Each ``EvaluationStore.put`` first appends its row count to ``$UQ_TEST_PUT_LOG`` (one line
per batch, written before the commit), so a test counts the evaluations a run computed and
stored, and so whether a resume recomputed anything.
"""

import os

from uqcore.store import EvaluationStore

_put = EvaluationStore.put


def _logged_put(self, model_name, cache_key, keys, *args, **kwargs):
    log = os.environ.get("UQ_TEST_PUT_LOG")
    if log:
        with open(log, "a") as fh:
            fh.write(f"{len(keys)}\n")
    return _put(self, model_name, cache_key, keys, *args, **kwargs)


EvaluationStore.put = _logged_put

if __name__ == "__main__":  # not again in process-pool workers, which import this file
    import sys

    from uqcore.cli import main

    main(sys.argv[1:])
