"""The ``uq`` command line: every command, and one-line errors with exit code 2."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from _core_helpers import run_uq, step_cli_args

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

STEP = step_cli_args()


def uq(capsys, *args) -> tuple[int, str, str]:
    return run_uq(capsys, *args)


def one_line_error(capsys, *args) -> str:
    rc, out, err = uq(capsys, *args)
    assert rc == 2, (out, err)
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err


def test_plugins_json(capsys):
    rc, out, _ = uq(capsys, "plugins", "--json")
    assert rc == 0
    rows = json.loads(out)
    assert {"name": "core-step", "kind": "model"}.items() <= next(
        r for r in rows if r["name"] == "core-step"
    ).items()
    assert {r["kind"] for r in rows} == {"model", "sampler", "surrogate"}
    rc, out, _ = uq(capsys, "plugins")
    assert rc == 0 and "core-poly" in out


def test_eval_describe_sample(capsys, tmp_path):
    rc, out, _ = uq(capsys, "eval", "core-step", "--set", "x=1.5", "--set", "velocity=2", "--json")
    assert rc == 0
    data = json.loads(out)
    assert set(data) == {"model", "inputs", "outputs", "seconds"}
    assert data["outputs"]["y"] == pytest.approx(2.0**0.5)
    assert data["inputs"] == {"x": 1.5, "velocity": 2.0}
    rc, out, _ = uq(capsys, "eval", "core-ishigami", "--option", "a=2", "--set", "x2=1.0")
    assert rc == 0 and out.startswith("y = ")
    rc, out, _ = uq(capsys, "describe", "core-step", "--option", "fail_above=3", "--json")
    assert rc == 0 and json.loads(out)["options"]["fail_above"] == 3
    csv = tmp_path / "d.csv"
    rc, _, _ = uq(
        capsys, "sample", "core-normal", "--random", "a=normal:0:1", "-n", "5", "--out", csv
    )
    assert rc == 0
    lines = csv.read_text().splitlines()
    assert lines[0] == "a" and len(lines) == 6


def test_run_composed_on_the_command_line_then_report(capsys, tmp_path):
    out_dir = tmp_path / "run"
    rc, out, err = uq(capsys, "run", *STEP, "--out", out_dir, "-O", "outputs.names=['y']")
    assert rc == 0, err
    assert "KS: Kolmogorov-Smirnov distance to the full model" in out
    assert "velocity=1.2" in out and "core-poly" in out
    res = json.loads((out_dir / "results.json").read_text())
    assert [c["fixed"]["velocity"] for c in res["cases"]] == [1.0, 1.2]
    assert set(res["cases"][0]["methods"]) == {"core-poly", "full"}
    assert (out_dir / "study.toml").exists() and (out_dir / "samples_velocity=1.2.csv").exists()
    assert not list(out_dir.glob("*.png"))
    rc, out, _ = uq(capsys, "report", out_dir)
    assert rc == 0
    pngs = sorted(p.name for p in out_dir.glob("*.png"))
    assert pngs == [
        "exceedance_y.png",
        "pdf_y_velocity=1.2.png",
        "pdf_y_velocity=1.png",
        "response_y_velocity=1.2.png",
        "response_y_velocity=1.png",
    ]
    # the results file itself is accepted, too
    rc, out, _ = uq(capsys, "report", out_dir / "results.json")
    assert rc == 0 and out.endswith(f"5 figures written to {out_dir}\n")
    # the copy of the study reruns as it is, and says what it reused
    rc, out, err = uq(capsys, "run", out_dir / "study.toml", "--out", out_dir, "--resume", "-q")
    assert rc == 0, err
    reused = re.search(
        r"resumed: (\d+) model evaluations reused from the store, (\d+) computed", out
    )
    assert reused is not None, out
    assert int(reused[1]) >= 2 * 200 and int(reused[2]) == 0  # both Monte Carlo samples


def test_example_studies_run(capsys, tmp_path):
    rc, _, err = uq(
        capsys, "run", EXAMPLES / "hopf_study.toml", "--out", tmp_path / "h", "-q",
        "--executor", "serial", "-O", "monte_carlo.size=300", "-O", "fixed.velocity=[25.0, 29.0]",
    )  # fmt: skip
    assert rc == 0, err
    source = (tmp_path / "h" / "study.source.toml").read_text()
    assert source == (EXAMPLES / "hopf_study.toml").read_text()
    res = json.loads((tmp_path / "h" / "results.json").read_text())
    assert set(res["cases"][1]["methods"]) == {
        "quadratic",
        "two-region-quadratic",
        "change-surface",
        "pce",
        "full",
    }
    assert (tmp_path / "h" / "exceedance_rms_tip.png").exists()


@pytest.mark.parametrize(
    "args, needle",
    [
        (["run", *STEP, "--model", "core-stpe"], "did you mean 'core-step'"),
        (["eval", "core-stpe"], "did you mean 'core-step'"),
        (["run", *STEP, "--surrogate", "core-pol"], "did you mean 'core-poly'"),
        (["run", *STEP, "-O", "monte_carlo.sise=3"], "did you mean 'size'"),
        (["run", *STEP, "--random", "x=normal:1.0:-0.2"], "random.x.std"),
        (["run", *STEP, "--random", "x=normal:1.0"], "random.x"),
        (["run", *STEP, "--fixed", "velocty=2"], "did you mean 'velocity'"),
        (["run", *STEP, "--design-size", "2"], "design.size >= 3"),
        (["run", "--model", "core-step"], "no random parameters"),
        (["eval", "core-step", "--option", "fail_above=0.5"], "non-finite"),
        (["eval", "core-step", "--set", "x=-1"], "inputs.x"),
        (["eval", "core-step", "--option", "fail_abov=1"], "did you mean 'fail_above'"),
        (["run", "--bogus-flag"], "No such option"),
        (["sample", "core-normal", "--random", "a=normal:0:1"], "-n"),
        (["report", "/nonexistent/dir"], "results.json"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, args, needle):
    err = one_line_error(capsys, *args, *(["--out", tmp_path / "o"] if args[0] == "run" else []))
    assert needle in err


def test_bad_study_files(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[model\nname = 'x'")
    assert "not valid TOML" in one_line_error(capsys, "run", bad)
    assert "not found" in one_line_error(capsys, "run", tmp_path / "missing.toml")
    typo = tmp_path / "typo.toml"
    typo.write_text((EXAMPLES / "hopf_study.toml").read_text().replace("[design]", "[desgn]"))
    assert "did you mean 'design'" in one_line_error(capsys, "run", typo)


def test_occupied_out_dir_and_foreign_or_damaged_store(capsys, tmp_path):
    out_dir = tmp_path / "o"
    out_dir.mkdir()
    (out_dir / "x").write_text("x")
    assert "--resume" in one_line_error(capsys, "run", *STEP, "--out", out_dir)
    assert "no evaluations.sqlite" in one_line_error(
        capsys, "run", *STEP, "--out", out_dir, "--resume"
    )
    good = tmp_path / "g"
    assert uq(capsys, "run", *STEP, "--out", good)[0] == 0
    err = one_line_error(capsys, "run", *STEP, "--mc", "201", "--out", good, "--resume")
    assert "another study" in err
    (good / "evaluations.sqlite").write_bytes(b"garbage" * 1000)
    assert "damaged" in one_line_error(capsys, "run", *STEP, "--out", good, "--resume")


def test_a_study_whose_runs_all_fail_is_one_line_but_keeps_its_results(capsys, tmp_path):
    rc, out, err = uq(capsys, "run", *STEP, "--option", "fail_above=0.0", "--out", tmp_path / "f")
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("error: study: every full-model run failed")
    res = json.loads((tmp_path / "f" / "results.json").read_text())
    full = res["cases"][0]["methods"]["full"]
    assert full["n_failed"] == 200 and full["stats"]["y"]["n"] == 0


def test_unwritable_output_and_malformed_scheduler_are_one_line(capsys, tmp_path):
    err = one_line_error(
        capsys, "sample", "lhs", "--random", "x=uniform:0:1", "-n", "4",
        "--out", tmp_path / "missing" / "dir" / "x.csv",
    )  # fmt: skip
    assert "No such file or directory" in err and "x.csv" in err
    err = one_line_error(capsys, "run", *STEP, "--out", tmp_path / "o", "--scheduler", "foo")
    assert err.startswith("error: --scheduler:")


COMMANDS = ["plugins", "run", "eval", "describe", "sample", "report"]


@pytest.mark.parametrize("command", COMMANDS)
def test_help_shows_plain_metavars_and_says_what_is_required(capsys, command):
    rc, out, _ = uq(capsys, command, "--help")
    assert rc == 0
    assert not re.search(r"<[a-z\[\]]+>|\{\w+\}", out), out  # no <list[str]>, no {model}
    for line in out.splitlines():
        if line.startswith("  --") and "--help" not in line:
            assert len(line.split()) > 1 or line.strip().endswith("/ --no-figures"), line


def test_top_level_help_and_version(capsys):
    rc, out, _ = uq(capsys, "--help")
    commands = out.split("Commands:")[1]
    assert rc == 0 and "..." not in commands  # no summary cut short
    assert all(f"  {c} " in commands for c in COMMANDS)
    rc, out, _ = uq(capsys, "--version")
    from uqcore import __version__

    assert rc == 0 and out == f"uq (uqcore) {__version__}\n"


def test_sample_and_run_help_document_every_form(capsys):
    _, out, _ = uq(capsys, "sample", "--help")
    text = " ".join(out.split())
    assert "--random NAME=DIST" in text and "[required]" in text.split("-n N")[0]
    for form in ("normal:MEAN:STD", "uniform:LOWER:UPPER", "truncnormal:MEAN:STD:LOWER:UPPER"):
        assert form in text
    assert "lognormal:MEAN:STD" in text and "required unless the sampler fixes" in text
    _, out, _ = uq(capsys, "run", "--help")
    text = " ".join(out.split())
    assert "--out DIR Output directory (default: results/<study name>)" in text
    assert "--figures / --no-figures Draw the PNG figures" in text
    assert "applied to every output" in text


def test_eval_and_describe_print_units_and_tables(capsys):
    rc, out, _ = uq(capsys, "eval", "core-step", "--set", "x=1.5")
    assert rc == 0
    first = out.splitlines()[0]
    assert re.fullmatch(r"y  = [0-9.e+-]+ \(dimensionless\)", first), first
    rc, out, err = uq(capsys, "describe", "core-step", "--option", "fail_above=3")
    assert rc == 0
    assert "building core-step and computing its diagnostics at the nominal inputs" in err
    assert "None" not in out and "{" not in out
    rows = {line.split()[0]: line.split() for line in out.splitlines() if line.startswith("  ")}
    assert rows["velocity"][:4] == ["velocity", "m/s", "1", "0"] and "100" in rows["velocity"]
    assert rows["x"][1] == "-" and rows["fail_above"] == ["fail_above", "3"]
    header = next(line for line in out.splitlines() if line.startswith("  input "))
    assert header.split() == ["input", "unit", "nominal", "valid", "range", "description"]
