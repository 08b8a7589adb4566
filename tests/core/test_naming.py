"""Path components built from user-supplied names cannot leave the run directory."""

from __future__ import annotations

import pytest

from uqcore.errors import UQInputError
from uqcore.study.naming import case_label, check_component, file_stem, path_under


@pytest.mark.parametrize(
    "bad",
    ["", ".", "..", "../x", "x/../../ESC", "/abs", "a/b", "a\\b", ".hidden", "-rf", "a..b",
     "x" * 101, "a b", "a\x00b", "é", 3, None],
)  # fmt: skip
def test_unsafe_components_are_refused(bad: object) -> None:
    with pytest.raises(UQInputError, match="cannot be part of a file name"):
        check_component(bad, "surrogate.label")


@pytest.mark.parametrize("good", ["rsm-two-region", "pce_4", "velocity=23", "v1.5e+02", "_x"])
def test_safe_components_pass(good: str) -> None:
    assert check_component(good, "label") == good


def test_case_label_names_swept_values() -> None:
    assert case_label({"velocity": 23.0}) == "velocity=23"
    assert case_label({"velocity": 23.5, "alpha": 1e-3}) == "velocity=23.5_alpha=0.001"
    assert case_label({}) == ""
    assert file_stem("pdf", "rms_tip", case_label({})) == "pdf_rms_tip"
    assert file_stem("pdf", "rms_tip", case_label({"velocity": 29.0})) == "pdf_rms_tip_velocity=29"


def test_path_under_stays_inside(tmp_path) -> None:
    assert path_under(tmp_path, "a.csv") == tmp_path / "a.csv"
    with pytest.raises(UQInputError):
        path_under(tmp_path, "../a.csv")
