"""Crafted results files: `uq report DIR` and `uq report DIR --html` never trip.

Each entry of the corpus changes one thing in a real run directory: ``results.json``
(wrong types, huge numbers, path-like output names and labels, deep nesting, non-UTF-8,
NaN/Infinity tokens, missing keys), ``timings.json`` or the samples CSV. Both commands
must either refuse it in one line naming the file and the field (exit 2) or, for a file
that is valid, write a correct report; in every case with nothing written outside the run
directory, 0 new modules imported (``sys.modules``) and 0 calls of ``os.system``,
``subprocess`` or ``importlib.import_module``. The directory also holds an importable
``evilmod.py`` for files that name it.
"""

from __future__ import annotations

import copy
import importlib
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from _core_helpers import run_uq, step_study

from uqcore.cli import main
from uqcore.study.config import parse_study
from uqcore.study.runner import run_study

EVILMOD = 'import pathlib\npathlib.Path("EVIL_IMPORTED").write_text("imported")\n'
Edit = Callable[[dict[str, Any]], Any]


def _set(path: str, value: Any) -> Edit:
    """Set the dotted ``path`` (list indices as numbers) of results.json to ``value``."""

    def edit(results: dict[str, Any]) -> None:
        *head, last = path.split(".")
        node: Any = results
        for key in head:
            node = node[int(key)] if isinstance(node, list) else node[key]
        node[int(last) if isinstance(node, list) else last] = value

    return edit


def _drop(path: str) -> Edit:
    def edit(results: dict[str, Any]) -> None:
        *head, last = path.split(".")
        node: Any = results
        for key in head:
            node = node[int(key)] if isinstance(node, list) else node[key]
        del node[last]

    return edit


def _method(results: dict[str, Any], case: int = 0) -> dict[str, Any]:
    return results["cases"][case]["methods"]["a"]


def _stats(results: dict[str, Any], case: int = 0) -> dict[str, Any]:
    return _method(results, case)["stats"]["y"]


def _rename_method(new: str) -> Edit:
    def edit(results: dict[str, Any]) -> None:
        for case in results["cases"]:
            case["methods"][new] = case["methods"].pop("a")

    return edit


def _rename_output(new: str) -> Edit:
    def edit(results: dict[str, Any]) -> None:
        text = json.dumps(results).replace('"y"', json.dumps(new))
        results.clear()
        results.update(json.loads(text))

    return edit


def _token(old: str, new: str) -> Edit:
    """Replace a number's text in the file (``NaN``, ``Infinity``, ``1e400``)."""

    def edit(results: dict[str, Any]) -> str:
        st = _stats(results)
        st["mean"] = 12345.678
        return json.dumps(results).replace("12345.678", new, 1)

    return edit


def _deep(n: int) -> Any:
    value: Any = 0
    for _ in range(n):
        value = [value]
    return value


def _no_units(model: str) -> Edit:
    def edit(results: dict[str, Any]) -> None:
        del results["units"]
        results["study"]["model"]["name"] = model
        results["model"]["name"] = model

    return edit


def _both(*edits: Edit) -> Edit:
    def edit(results: dict[str, Any]) -> None:
        for e in edits:
            e(results)

    return edit


REFUSED = "refused"
VALID = "valid"

# name -> (what to do to the run directory, "refused" or "valid", the file named, needle)
# An edit is a function of results.json (returning None: the edited dict is written; a
# str or bytes: written as it is), or ("timings.json" | "samples", content).
CORPUS: dict[str, tuple[Any, str, str, str]] = {
    # -- encoding, syntax, size ------------------------------------------------------------
    "non-utf8": (lambda r: b"\xff\xfe" + json.dumps(r).encode(), REFUSED, "results", "UTF-8"),
    "latin-1-string": (
        lambda r: json.dumps({**r, "uqcore_version": "\xe9"}, ensure_ascii=False).encode("latin-1"),
        REFUSED,
        "results",
        "UTF-8",
    ),
    "empty-file": (lambda r: "", REFUSED, "results", "not valid JSON"),
    "python-literal": (lambda r: "{'cases': []}", REFUSED, "results", "not valid JSON"),
    "truncated": (lambda r: json.dumps(r)[:500], REFUSED, "results", "not valid JSON"),
    "nan-token": (_token("12345.678", "NaN"), REFUSED, "results", "NaN"),
    "infinity-token": (_token("12345.678", "Infinity"), REFUSED, "results", "Infinity"),
    "minus-infinity-token": (_token("12345.678", "-Infinity"), REFUSED, "results", "Infinity"),
    "float-overflow": (_token("12345.678", "1e400"), REFUSED, "results", ".mean"),
    "int-of-5000-digits": (_token("12345.678", "9" * 5000), REFUSED, "results", "not valid JSON"),
    "huge-swept-value": (_set("cases.0.swept.velocity", 1e300), REFUSED, "results", "swept"),
    "huge-count": (lambda r: _method(r).update(n_model_evaluations=10**30), VALID, "", ""),
    "deep-array-text": (lambda r: "[" * 100_000, REFUSED, "results", "nested too deeply"),
    "deep-options": (
        lambda r: r["study"]["model"].update(options={"x": _deep(200)}),
        REFUSED,
        "results",
        "nested deeper",
    ),
    # -- the shape of the whole file -------------------------------------------------------
    "top-level-list": (lambda r: "[]", REFUSED, "results", "not a table"),
    "top-level-string": (lambda r: '"cases"', REFUSED, "results", "not a table"),
    "top-level-null": (lambda r: "null", REFUSED, "results", "not a table"),
    "cases-a-number": (lambda r: '{"cases": 5, "outputs": ["y"]}', REFUSED, "results", "cases"),
    "cases-5-only": (lambda r: '{"cases": 5}', REFUSED, "results", "outputs"),
    "cases-of-numbers": (_set("cases", [5]), REFUSED, "results", "cases[0]"),
    "cases-empty": (_set("cases", []), REFUSED, "results", "cases: empty"),
    "no-cases": (_drop("cases"), REFUSED, "results", "cases: missing"),
    "no-outputs": (_drop("outputs"), REFUSED, "results", "outputs: missing"),
    "outputs-a-string": (_set("outputs", "y"), REFUSED, "results", "outputs"),
    "units-a-number": (_set("units.y", 1), REFUSED, "results", "units.y"),
    "random-without-name": (
        _set("random", [{"distribution": "normal"}]),
        REFUSED,
        "results",
        "random[0].name",
    ),  # fmt: skip
    # -- cases -----------------------------------------------------------------------------
    "case-without-index": (_drop("cases.0.index"), REFUSED, "results", "cases[0].index: missing"),
    "case-index-a-string": (_set("cases.1.index", "1"), REFUSED, "results", "cases[1].index"),
    "case-index-negative": (_set("cases.0.index", -1), REFUSED, "results", "cases[0].index"),
    "case-index-boolean": (_set("cases.0.index", True), REFUSED, "results", "cases[0].index"),
    "case-without-swept": (_drop("cases.0.swept"), REFUSED, "results", "cases[0].swept"),
    "swept-a-string": (_set("cases.0.swept.velocity", "23"), REFUSED, "results", "swept.velocity"),
    "swept-differs": (_set("cases.1.swept", {"alpha": 1.0}), REFUSED, "results", "cases[1].swept"),
    "swept-path-name": (
        _set("cases.0.swept", {"velocity/../../x": 1.0}),
        REFUSED,
        "results",
        "swept key",
    ),  # fmt: skip
    "methods-a-list": (_set("cases.0.methods", []), REFUSED, "results", "cases[0].methods"),
    "no-methods": (_drop("cases.0.methods"), REFUSED, "results", "cases[0].methods: missing"),
    "no-run-count": (
        _drop("cases.0.methods.a.n_model_evaluations"),
        REFUSED,
        "results",
        "n_model_evaluations: missing",
    ),  # fmt: skip
    "mean-a-string": (_set("cases.0.methods.a.stats.y.mean", "0.3"), REFUSED, "results", ".mean"),
    "no-mean": (_drop("cases.0.methods.a.stats.y.mean"), REFUSED, "results", "mean: missing"),
    "exceedance-a-list": (
        _set("cases.0.methods.a.stats.y.exceedance", [0.3]),
        REFUSED,
        "results",
        "exceedance",
    ),  # fmt: skip
    "level-not-a-number": (
        lambda r: _stats(r).update(exceedance={"abc": 0.5}),
        REFUSED,
        "results",
        "not a level",
    ),  # fmt: skip
    "level-infinite": (
        lambda r: _stats(r).update(exceedance={"inf": 0.5}),
        REFUSED,
        "results",
        "not a level",
    ),  # fmt: skip
    "interval-of-one": (
        lambda r: _stats(r).update(exceedance_ci={"0.3": [0.1]}),
        REFUSED,
        "results",
        "exceedance_ci",
    ),  # fmt: skip
    "histogram-of-strings": (
        lambda r: _stats(r)["histogram"].update(edges=["a", "b"]),
        REFUSED,
        "results",
        "histogram.edges[0]",
    ),  # fmt: skip
    "histogram-lengths": (
        lambda r: _stats(r)["histogram"]["density"].append(1.0),
        REFUSED,
        "results",
        "histogram",
    ),  # fmt: skip
    "curve-lengths": (
        lambda r: _method(r)["curves"]["y"]["x"]["y"].append(1.0),
        REFUSED,
        "results",
        "curves.y.x",
    ),  # fmt: skip
    "training-lengths": (
        lambda r: r["cases"][0]["training"]["inputs"]["x"].append(1.0),
        REFUSED,
        "results",
        "cases[0].training",
    ),  # fmt: skip
    # -- names that become file names or figure text ---------------------------------------
    "output-up-two": (_rename_output("../../escaped"), REFUSED, "results", "outputs[0]"),
    "output-absolute": (_rename_output("/tmp/escaped"), REFUSED, "results", "outputs[0]"),
    "output-hidden": (_rename_output(".hidden"), REFUSED, "results", "outputs[0]"),
    "output-empty": (_rename_output(""), REFUSED, "results", "outputs[0]"),
    "label-escapes": (_rename_method("x/../../../ESC"), REFUSED, "results", "methods key"),
    "label-dash": (_rename_method("-rf"), REFUSED, "results", "methods key"),
    "label-mathtext": (_rename_method("$\\frac{$"), REFUSED, "results", "methods key"),
    "samples-up-two": (
        _set("cases.0.samples_file", "../../samples.csv"),
        REFUSED,
        "file name",
        "samples.csv",
    ),  # fmt: skip
    "samples-absolute": (
        _set("cases.0.samples_file", "/etc/passwd"),
        REFUSED,
        "file name",
        "/etc/passwd",
    ),  # fmt: skip
    "samples-a-number": (_set("cases.0.samples_file", 5), REFUSED, "results", "samples_file"),
    "samples-is-the-study": (
        _set("cases.0.samples_file", "study.toml"),
        REFUSED,
        "study.toml",
        "row 2",
    ),  # fmt: skip
    # -- valid files that look odd ---------------------------------------------------------
    "units-mathtext": (_set("units.y", "$\\frac{$"), VALID, "", ""),
    "ci-method-mathtext": (_set("exceedance_ci_method", "$\\x^{"), VALID, "", ""),
    "html-in-description": (
        lambda r: r["study"]["study"].update(description="<script>alert(1)</script>"),
        VALID,
        "",
        "",
    ),
    "unknown-keys": (
        lambda r: r.update(__reduce__=["os:system", ["touch PWNED"]]),
        VALID,
        "",
        "",
    ),  # fmt: skip
    "model-os-system": (_no_units("os:system"), VALID, "", ""),
    "model-evilmod": (_no_units("evilmod"), VALID, "", ""),
    "model-subprocess": (
        _both(
            _no_units("subprocess:run"),
            lambda r: r["study"]["model"].update(options={"args": ["id"]}),
        ),
        VALID,
        "",
        "",
    ),  # fmt: skip
    # -- timings.json and the samples CSV --------------------------------------------------
    "timings-non-utf8": (("timings.json", b"\xff{}"), REFUSED, "timings", "UTF-8"),
    "timings-a-list": (("timings.json", "[]"), REFUSED, "timings", "not a table"),
    "timings-cases-5": (("timings.json", '{"cases": 5}'), REFUSED, "timings", "cases"),
    "timings-seconds-text": (
        ("timings.json", '{"cases": [{"index": 0, "methods": {"a": {"seconds": "abc"}}}]}'),
        REFUSED,
        "timings",
        "seconds",
    ),
    "timings-inside-results": (_set("timings", {"cases": 5}), REFUSED, "results", "timings.cases"),
    "timings-nan": (("timings.json", '{"wall": NaN}'), REFUSED, "timings", "NaN"),
    "study-toml-non-utf8": (("study.toml", b"[study]\nname = '\xff'\n"), VALID, "", ""),
    "samples-non-utf8": (("samples", b"x,full:y\n\xff,1\n"), REFUSED, "csv", "CSV"),
    "samples-ragged": (("samples", "x,full:y\n1\n"), REFUSED, "csv", "row 2"),
    "samples-text": (("samples", "x,full:y\nabc,1\n"), REFUSED, "csv", "row 2"),
    "samples-infinite": (("samples", "x,full:y\ninf,1\n"), REFUSED, "csv", "row 2"),
}


def uq(capsys, *args) -> tuple[int, str, str]:
    return run_uq(capsys, *args)


@pytest.fixture(scope="module")
def good_run(tmp_path_factory, core_plugin):
    """A finished swept study with two surrogates and a reference; reported once (also
    without units, so the model is built), so that every module the report needs is
    imported before the corpus is read."""
    out = tmp_path_factory.mktemp("good") / "run"
    raw = step_study(outputs={"levels": [0.3], "names": ["y"]})
    raw["surrogate"] = [{"name": "core-poly", "label": "a"}, {"name": "core-poly", "label": "b"}]
    run_study(parse_study(raw), out)
    warm = out.parent / "warm"
    shutil.copytree(out, warm)
    results = json.loads((warm / "results.json").read_text())
    del results["units"]
    (warm / "results.json").write_text(json.dumps(results))
    for args in (["report", warm], ["report", warm, "--html"]):
        try:
            main([str(a) for a in args])
        except SystemExit as exc:
            assert not exc.code
    return out


@pytest.fixture
def recorded_calls(monkeypatch):
    """Every call of os.system, os.popen, subprocess's runners and import_module."""
    calls: list[str] = []

    def recorder(name):
        def record(*args, **kwargs):
            calls.append(f"{name}{args}")
            raise AssertionError(f"{name} called")

        return record

    for mod, name in [
        (os, "system"),
        (os, "popen"),
        (os, "execv"),
        (os, "execvp"),
        (os, "posix_spawn"),
        (subprocess, "Popen"),
        (subprocess, "run"),
        (subprocess, "call"),
        (subprocess, "check_call"),
        (subprocess, "check_output"),
        (importlib, "import_module"),
    ]:
        monkeypatch.setattr(mod, name, recorder(f"{mod.__name__}.{name}"))
    return calls


def _prepare(run: Path, edit: Any, good: dict[str, Any]) -> str:
    """Apply ``edit`` to the copy ``run``; returns the path of the file it changed."""
    if isinstance(edit, tuple):
        target, content = edit
        if target == "samples":
            target = good["cases"][0]["samples_file"]
        path = run / target
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)
        return str(path)
    results = copy.deepcopy(good)
    written = edit(results)
    path = run / "results.json"
    if written is None:
        path.write_text(json.dumps(results))
    elif isinstance(written, bytes):
        path.write_bytes(written)
    else:
        path.write_text(written)
    return str(path)


def _outside(root: Path, run: Path) -> set[str]:
    """Every path under ``root`` that is not inside ``run``."""
    return {str(p.relative_to(root)) for p in root.rglob("*") if run not in p.parents}


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_a_crafted_results_file_is_one_line_or_a_correct_report(
    name, good_run, tmp_path, monkeypatch, capsys, recorded_calls
):
    edit, verdict, named, needle = CORPUS[name]
    run = tmp_path / "deep" / "run"
    shutil.copytree(good_run, run, ignore=shutil.ignore_patterns("*.png", "report.html"))
    good = json.loads((good_run / "results.json").read_text())
    changed = _prepare(run, edit, good)
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    (cwd / "evilmod.py").write_text(EVILMOD)
    monkeypatch.chdir(cwd)
    monkeypatch.syspath_prepend(str(cwd))
    outside = _outside(tmp_path, run)
    before_modules = set(sys.modules)
    for args in (["report", run], ["report", run, "--html"]):
        rc, out, err = uq(capsys, *args)
        assert "Traceback" not in err
        if verdict == REFUSED:
            assert rc == 2, (out, err)
            assert err.startswith("error: ") and err.count("\n") == 1, err
            file = {"results": changed, "timings": changed, "csv": changed}.get(named, named)
            assert file in err and needle in err, err
        else:
            assert rc == 0, err
            assert "figures written" in out
            if "--html" in args:
                page = (run / "report.html").read_text()
                assert "<script>" not in page
                assert page.count("<img ") == len(list(run.glob("*.png")))
    assert len(list(run.glob("*.png"))) == (5 if verdict == VALID else 0)
    assert recorded_calls == []
    assert set(sys.modules) - before_modules == set()
    assert "evilmod" not in sys.modules and not (cwd / "EVIL_IMPORTED").exists()
    assert _outside(tmp_path, run) == outside  # nothing written outside the run directory


def test_the_corpus_covers_every_kind_of_damage():
    assert len(CORPUS) >= 60
    verdicts = [v for _, v, _, _ in CORPUS.values()]
    assert verdicts.count(VALID) >= 5 and verdicts.count(REFUSED) >= 50
