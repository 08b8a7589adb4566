"""Figures and the HTML report of a run: units, styles, names, safety, self-containment."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from _core_helpers import run_uq, step_study
from matplotlib.figure import Figure

from uqcore.plotting import axis_label, method_styles, model_units, render_figures
from uqcore.report import report_html
from uqcore.study.config import parse_study
from uqcore.study.results import read_results
from uqcore.study.runner import run_study


def uq(capsys, *args) -> tuple[int, str, str]:
    return run_uq(capsys, *args)


def two_methods(**changes):
    """The step study with two surrogates that coincide exactly (same method, same data)."""
    raw = step_study(outputs={"levels": [0.3], "names": ["y"]}, **changes)
    raw["surrogate"] = [{"name": "core-poly", "label": "a"}, {"name": "core-poly", "label": "b"}]
    return raw


@pytest.fixture(scope="module")
def swept_run(tmp_path_factory, core_plugin):
    out = tmp_path_factory.mktemp("swept") / "run"
    run_study(parse_study(two_methods()), out)
    return out


@pytest.fixture(scope="module")
def single_run(tmp_path_factory, core_plugin):
    out = tmp_path_factory.mktemp("single") / "run"
    run_study(parse_study(two_methods(fixed={"velocity": 1.1})), out)
    return out


@pytest.fixture
def drawn(monkeypatch):
    """Every figure saved: its file name and its axes, captured just before saving."""
    figures: dict[str, Figure] = {}
    save = Figure.savefig

    def capture(self, path, *args, **kwargs):
        figures[Path(path).name] = self
        return save(self, path, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", capture)
    return figures


def test_figure_names_are_case_labels(swept_run):
    files = render_figures(read_results(swept_run), swept_run)
    assert sorted(p.name for p in files) == [
        "exceedance_y.png",
        "pdf_y_velocity=1.2.png",
        "pdf_y_velocity=1.png",
        "response_y_velocity=1.2.png",
        "response_y_velocity=1.png",
    ]
    assert all(p.parent == swept_run and p.stat().st_size > 1000 for p in files)


def test_every_axis_has_its_unit_and_no_legend_covers_data(swept_run, drawn):
    render_figures(read_results(swept_run), swept_run)
    assert len(drawn) == 5
    for name, fig in drawn.items():
        axes = [ax for ax in fig.axes if ax.get_visible() and ax.get_label() != "<colorbar>"]
        for ax in axes:
            assert ax.get_legend() is None, name  # legends sit outside the axes
            xl, yl = ax.get_xlabel(), ax.get_ylabel()
            assert yl, name
            if name.startswith("exceedance"):
                assert xl == "velocity [m/s]" and yl.startswith("P(y > 0.3")
            elif name.startswith("pdf"):
                assert xl == "y [-]" and yl == "probability density"
            else:
                assert (xl, yl) == ("x [-]", "y [-]")
        assert fig.legends, name
        assert fig.get_suptitle() or axes[0].get_title(), name


def test_coinciding_methods_stay_visible(swept_run, drawn):
    render_figures(read_results(swept_run), swept_run)
    ax = drawn["response_y_velocity=1.png"].axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    a, b = lines["a"], lines["b"]
    assert list(a.get_ydata()) == list(b.get_ydata())  # the same curve ...
    assert (a.get_linestyle(), a.get_marker()) != (b.get_linestyle(), b.get_marker())
    assert a.get_markevery() != b.get_markevery()  # ... marked at different places
    assert a.get_zorder() < b.get_zorder()  # in the study's order
    styles = method_styles(["b", "full", "a"])
    assert styles["full"]["marker"] == "s" and styles["b"] != styles["a"]


def test_a_study_with_nothing_swept_draws_methods_side_by_side(single_run, drawn):
    files = render_figures(read_results(single_run), single_run)
    assert sorted(p.name for p in files) == ["exceedance_y.png", "pdf_y.png", "response_y.png"]
    ax = drawn["exceedance_y.png"].axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["a", "b", "full"]
    assert "case" not in ax.get_xlabel()


def test_units_come_from_the_model_when_results_lack_them(swept_run):
    results = read_results(swept_run)
    assert results["units"] == {"x": "1", "velocity": "m/s", "y": "1", "y2": "1"}
    del results["units"]
    assert model_units(results)["velocity"] == "m/s"
    results["study"]["model"]["name"] = "no-such-model"
    assert model_units(results) == {}
    assert axis_label("velocity", {"velocity": "m/s"}) == "velocity [m/s]"
    assert axis_label("y", {"y": "1"}) == "y [-]" and axis_label("z", {}) == "z"


@pytest.mark.parametrize(
    "field, value",
    [
        ("outputs", ["../../escaped"]),
        ("samples_file", "../../samples.csv"),
        ("swept", {"velocity/../../x": 1.0}),
    ],
)
def test_a_crafted_results_file_cannot_write_or_read_outside_the_run(
    capsys, tmp_path, swept_run, field, value
):
    run = tmp_path / "deep" / "run"
    run.mkdir(parents=True)
    results = json.loads((swept_run / "results.json").read_text())
    for case in results["cases"]:
        case["samples_file"] = None
        case[field] = value
    if field == "outputs":
        results["outputs"] = value
    (run / "results.json").write_text(json.dumps(results))
    (tmp_path / "samples.csv").write_text("x\n1\n")
    rc, _, err = uq(capsys, "report", run)
    assert rc == 2 and err.startswith("error: ") and err.count("\n") == 1, err
    assert "file name" in err or f"{run / 'results.json'}: " in err, err  # refused on reading
    assert sorted(p.name for p in tmp_path.rglob("*")) == [
        "deep",
        "results.json",
        "run",
        "samples.csv",
    ]


def test_report_names_exactly_what_is_missing(capsys, tmp_path):
    rc, _, err = uq(capsys, "report", tmp_path / "results" / "x")
    where = tmp_path / "results" / "x"
    assert rc == 2
    assert err == (
        f"error: {where}/results.json: no such file (run `uq run STUDY.toml --out {where}` "
        "first, or give the --out directory of a finished run)\n"
    )
    (tmp_path / "empty").mkdir()
    rc, _, err = uq(capsys, "report", tmp_path / "empty" / "results.json")
    assert rc == 2 and f"{tmp_path / 'empty'}/results.json: no such file" in err


def test_html_report_is_one_self_contained_page(capsys, swept_run):
    rc, out, err = uq(capsys, "report", swept_run, "--html")
    assert rc == 0, err
    page = (swept_run / "report.html").read_text()
    assert f"report: {swept_run / 'report.html'}" in out
    imgs = re.findall(r'<img src="([^"]*)"', page)
    assert len(imgs) == 5 and all(s.startswith("data:image/png;base64,") for s in imgs)
    assert not re.search(r"(src|href)=\"(?!data:)", page)  # nothing fetched from anywhere
    assert "<script" not in page and "http://" not in page and "https://" not in page
    for needle in ("core-step", "velocity=1.2", "P(&gt; 0.3)", "study hash", "[study]"):
        assert needle in page


def test_html_report_escapes_what_it_reads(swept_run):
    results = read_results(swept_run)
    results["study"]["study"]["name"] = "<script>alert(1)</script>"
    results["cases"][0]["warnings"] = ['<img src="http://x">']
    page = report_html(results, swept_run, [])
    assert "<script>" not in page and '<img src="http' not in page
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in page


def test_report_script_names_a_missing_run_and_writes_nowhere(tmp_path):
    import subprocess
    import sys

    script = Path(__file__).resolve().parents[2] / "examples" / "attar_dowell_report.py"
    run = tmp_path / "results" / "attar_dowell_1d"
    done = subprocess.run(
        [sys.executable, str(script), str(run)], capture_output=True, text=True, cwd=tmp_path
    )
    assert done.returncode == 2
    assert done.stderr == (
        f"error: {run}/results.json: no such file (run `uq run "
        f"examples/attar_dowell_1d.toml --out {run}` first)\n"
    )
    assert list(tmp_path.iterdir()) == []


def test_the_exceedance_title_says_what_the_bars_are(swept_run, drawn, tmp_path):
    from uqcore.plotting import plot_exceedance

    results = read_results(swept_run)
    plot_exceedance(results, "y", tmp_path / "own.png", {})
    title = drawn["own.png"].get_suptitle()
    assert "bars: each surrogate's own 95% error interval" in title, title
    assert "full model: Wilson 95% confidence interval of its Monte Carlo sample" in title
    for case in results["cases"]:  # surrogates without an interval of their own
        for entry in case["methods"].values():
            entry["stats"]["y"].pop("surrogate_ci", None)
    plot_exceedance(results, "y", tmp_path / "sampled.png", {})
    title = drawn["sampled.png"].get_suptitle()
    assert "own" not in title, title
    assert "surrogates: Wilson 95% interval of their Monte Carlo sample" in title
