"""``python _core_cli.py ARGS``: the ``uq`` command with the test plugin registered."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _core_plugin  # noqa: E402

_core_plugin.install()

if __name__ == "__main__":  # not again in process-pool workers, which import this file
    from uqcore.cli import main

    main(sys.argv[1:])
