"""The converged-wing study file: it validates (plan only, no march), it is the paper's 1-D
study but for the model options and the levels, and its options are those docs/converged.md
documents."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

from uqcore.errors import UQInputError
from uqcore.study import build_plan
from uqcore.study.config import load_study

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "attar_dowell_converged_1d.toml"
EXAMPLE_2D = ROOT / "examples" / "attar_dowell_converged_2d.toml"
PAPER = ROOT / "examples" / "attar_dowell_1d.toml"
PAPER_2D = ROOT / "examples" / "attar_dowell_2d.toml"
DOCS = ROOT / "docs" / "converged.md"


def _toml(path: Path) -> dict:
    with path.open("rb") as f:
        return tomllib.load(f)


def _documented_options() -> dict[str, object]:
    """The ``| `option` | value | ... |`` rows of the option table in docs/converged.md."""
    text = DOCS.read_text(encoding="utf-8")
    table = text.split("<!-- options -->")[1]
    rows = re.findall(r"^\| `(\w+)` \| `([^`]+)` \|", table, flags=re.M)
    return {k: tomllib.loads(f"v = {v}")["v"] for k, v in rows}


def test_example_validates_without_marching():
    study = load_study(EXAMPLE)
    plan = build_plan(study, None)
    assert plan.outputs == ("rms_tip",)
    assert [c["velocity"] for c in study.cases()] == [23.0, 25.0, 27.0, 29.0, 31.0]
    assert study.monte_carlo.size == 5000 and study.monte_carlo.reference == 64
    model = plan.model
    assert model.inplane == "full" and model.saturate
    # the step the docs state: U dt = 1/80 root chord
    assert model.dt_factor / model.n_chordwise == pytest.approx(1 / 80)


def test_options_are_the_documented_ones():
    assert _toml(EXAMPLE)["model"]["options"] == _documented_options()


def test_the_paper_study_but_for_model_and_levels():
    conv, paper = _toml(EXAMPLE), _toml(PAPER)
    for key in ("random", "fixed", "design", "surrogate"):
        assert conv[key] == paper[key], key
    same_mc = {k: v for k, v in paper["monte_carlo"].items() if k != "reference"}
    assert {k: v for k, v in conv["monte_carlo"].items() if k != "reference"} == same_mc
    # the paper's levels scaled by one factor (the mean-parameter LCO ratio at 31 m/s), to
    # the rounding of the file, and the levels the docs state
    low, high = conv["outputs"]["levels"]
    ratios = [c / p for c, p in zip((low, high), paper["outputs"]["levels"], strict=True)]
    assert abs(ratios[0] / ratios[1] - 1) < 0.02
    assert f"**{low:g} and {high:g}**" in DOCS.read_text(encoding="utf-8")


def test_the_2d_file_is_the_paper_2d_study_on_the_same_wing():
    conv, paper, one = _toml(EXAMPLE_2D), _toml(PAPER_2D), _toml(EXAMPLE)
    assert conv["model"] == one["model"] and conv["outputs"] == one["outputs"]
    for key in ("random", "fixed", "design", "surrogate"):
        assert conv[key] == paper[key], key
    assert conv["monte_carlo"]["reference"] == 64
    plan = build_plan(load_study(EXAMPLE_2D), None)
    assert [d.x.shape for d in plan.designs][0] == (15, 2)


def test_a_mistyped_option_is_one_line_naming_it(tmp_path):
    bad = EXAMPLE.read_text(encoding="utf-8").replace('inplane = "full"', 'inplane = "ful"')
    path = tmp_path / "bad.toml"
    path.write_text(bad, encoding="utf-8")
    with pytest.raises(UQInputError, match="options.inplane"):
        build_plan(load_study(path), None)
