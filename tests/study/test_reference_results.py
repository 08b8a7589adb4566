"""The study runner's statistics are those it gave before it was split into rooms.

``tests/study/reference/*.json`` were written by the runner before the split (see
``reference_studies.py``); every value there must be found, unchanged, in a new run's
results.json. New keys may be added; nothing pinned may change or disappear. Bit for bit
on the machine that recorded them, to round-off on another (:mod:`uqcore.frozen`).
"""

from __future__ import annotations

import json
from typing import Any

import pytest
from reference_studies import REFERENCE, STUDIES, pinned, run_reduced

from uqcore.frozen import same_as_frozen


def _assert_contains(ref: Any, new: Any, recorded_on: str | None, where: str = "") -> None:
    if isinstance(ref, dict):
        assert isinstance(new, dict), where
        for key, value in ref.items():
            assert key in new, f"{where}.{key} missing"
            _assert_contains(value, new[key], recorded_on, f"{where}.{key}")
    elif isinstance(ref, list):
        assert isinstance(new, list) and len(new) == len(ref), where
        for i, (a, b) in enumerate(zip(ref, new)):
            _assert_contains(a, b, recorded_on, f"{where}[{i}]")
    else:
        assert same_as_frozen(new, ref, recorded_on), f"{where}: {new!r} != {ref!r}"


@pytest.mark.parametrize("name", list(STUDIES))
def test_statistics_unchanged_on_the_example_studies(name, tmp_path):
    reference = json.loads((REFERENCE / f"{name}.json").read_text())
    recorded_on = reference.pop("numerics_fingerprint", None)
    _assert_contains(reference, pinned(run_reduced(name, tmp_path / "out")), recorded_on, name)
