"""A resume after an upgrade of the model's package says that nothing can be reused.

The package's version is part of every store key, so after an upgrade every stored
evaluation is recomputed. The store records the versions its rows were made with, and a
``--resume`` that finds only other versions says so in one line on stderr, before any
computing; what is computed does not change.
"""

from __future__ import annotations

import filecmp
import shutil

import pytest
from _core_helpers import run_uq, step_cli_args

import uqcore.store

STEP = step_cli_args(mc=60, velocities="1.0")


def uq(capsys, *args) -> tuple[int, str, str]:
    return run_uq(capsys, *args)


def _upgrade(monkeypatch, version: str) -> None:
    monkeypatch.setattr(uqcore.store, "model_version", lambda name: version)


@pytest.fixture
def finished(capsys, tmp_path, monkeypatch):
    _upgrade(monkeypatch, "uq-core-tests==1.0")
    out = tmp_path / "run"
    rc, _, err = uq(capsys, "run", *STEP, "--out", out)
    assert rc == 0, err
    return out


def test_a_resume_after_an_upgrade_says_nothing_is_reused(finished, capsys, monkeypatch):
    same = finished.parent / "same"
    shutil.copytree(finished, same)
    rc, out, err = uq(capsys, "run", *STEP, "--out", same, "--resume")
    assert rc == 0 and err == "", err  # same version: everything reused, no note
    assert "computed now" in out and ", 0 computed now" in out

    stored = finished / "evaluations.sqlite"
    with uqcore.store.EvaluationStore(stored, _hash(finished), lock=False) as store:
        n = len(store)
        assert store.versions("core-step") == ["uq-core-tests==1.0"]
    _upgrade(monkeypatch, "uq-core-tests==2.0")
    rc, out, err = uq(capsys, "run", *STEP, "--out", finished, "--resume")
    assert rc == 0, err
    assert err == (
        f"note: {n} stored model evaluations of uq-core-tests==1.0, this is "
        "uq-core-tests==2.0: none can be reused, every evaluation is computed anew\n"
    )
    assert f"resumed: 0 model evaluations reused from the store, {n} computed now" in out
    assert filecmp.cmp(finished / "results.json", same / "results.json", shallow=False)
    with uqcore.store.EvaluationStore(stored, _hash(finished), lock=False) as store:
        assert store.versions("core-step") == ["uq-core-tests==1.0", "uq-core-tests==2.0"]
        assert store.stale_versions("core-step") == []  # now some rows are of 2.0

    rc, out, err = uq(capsys, "run", *STEP, "--out", finished, "--resume")
    assert rc == 0 and err == "", err  # resumed again under 2.0: reused, no note


def _hash(run) -> str:
    import json

    return json.loads((run / "results.json").read_text())["study_hash"]
