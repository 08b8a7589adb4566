"""The bad-input suite: every case is one line on stderr, ``error: <field>: ...``, exit 2.

One table of cases, five kinds, run in-process through ``uqcore.cli.main`` (the ``uq``
command) with the test plugin registered:

- ``cli``: command-line arguments (``--mc``, ``--set``, ``-n``, ``--option`` ...);
- ``toml``: a study file (a study dict written as TOML, or raw bytes);
- ``option``: a model option through ``uq eval MODEL --option`` (or the environment);
- ``store``: one damaged row or table of a finished run's store, then ``--resume``;
- ``surrogate``: a crafted surrogate file loaded through the CLI's error guard.

Each case names the needle its one line must contain (the field at fault). None may be
accepted (exit 0), none may print a traceback.
"""

from __future__ import annotations

import copy
import math
import shutil
import sqlite3
from pathlib import Path

import pytest
import typer
from _core_helpers import run_uq, step_cli_args

from uqcore.cli import _guarded, main
from uqcore.study.config import dumps_toml
from uqcore.surrogate import Surrogate

nan, inf = math.nan, math.inf
BIG, HUGE = str(10**12), str(10**30)

STEP = step_cli_args(surrogate=False)

BASE = {
    "model": {"name": "core-step"},
    "random": {"x": "normal:1.0:0.2"},
    "fixed": {"velocity": [1.0, 1.2]},
    "design": {"sampler": "core-normal", "size": 8},
    "surrogate": [{"name": "core-poly"}],
    "monte_carlo": {"size": 200, "sampler": "core-normal", "reference": True},
    "outputs": {"levels": [0.3]},
    "run": {"executor": "serial", "figures": False},
}


def run(*extra: str, surrogate: str = "core-poly") -> list[str]:
    """``uq run`` of the step study with ``extra`` arguments (``--out`` is added)."""
    return ["run", *STEP, "--surrogate", surrogate, *extra]


def study(*changes: tuple[str, object], drop: tuple[str, ...] = ()) -> dict:
    """The base study with dotted fields set (``"surrogate.0.label"``) or dropped."""
    raw = copy.deepcopy(BASE)
    for key, value in changes:
        *path, last = key.split(".")
        node: object = raw
        for part in path:
            node = node[int(part)] if isinstance(node, list) else node.setdefault(part, {})
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value
    for key in drop:
        raw.pop(key)
    return raw


def sur(name: str, **params: object) -> dict:
    return study(("surrogate", [{"name": name, "params": params}]))


CLI = [
    # sizes, seeds and counts
    ("mc-1e12", run("--mc", BIG), "monte_carlo.size"),
    ("mc-1e30", run("--mc", HUGE), "monte_carlo.size"),
    ("mc-0", run("--mc", "0"), "monte_carlo.size"),
    ("mc-negative", run("--mc", "-5"), "monte_carlo.size"),
    ("mc-text", run("--mc", "abc"), "--mc"),
    ("design-size-1e12", run("--design-size", BIG), "design.size"),
    ("design-size-1e30", run("--design-size", HUGE), "design.size"),
    ("design-size-0", run("--design-size", "0"), "design.size"),
    ("design-size-too-small", run("--design-size", "2"), "design.size"),
    ("design-seed-negative", run("--design-seed", "-1"), "design.seed"),
    ("mc-seed-negative", run("--mc-seed", "-1"), "monte_carlo.seed"),
    ("mc-seed-2**64", run("--mc-seed", str(2**64)), "monte_carlo.seed"),
    ("workers-0", run("--workers", "0"), "run.workers"),
    ("workers-1e5", run("--workers", "100000"), "run.workers"),
    ("batch-size-0", run("--batch-size", "0"), "run.batch_size"),
    ("batch-size-1e12", run("--batch-size", BIG), "run.batch_size"),
    ("executor-typo", run("--executor", "proces"), "run.executor"),
    ("scheduler-malformed", run("--scheduler", "foo"), "--scheduler"),
    # levels and numbers
    ("level-nan", run("--level", "nan"), "outputs.levels"),
    ("level-inf", run("--level", "inf"), "outputs.levels"),
    ("level-minus-inf", run("--level", "-inf"), "outputs.levels"),
    ("level-text", run("--level", "abc"), "--level"),
    ("fixed-empty-entry", run("--fixed", "velocity=27,,28"), "--fixed velocity"),
    ("fixed-open-bracket", run("--fixed", "velocity=[27"), "--fixed velocity"),
    ("fixed-close-bracket", run("--fixed", "velocity=27]"), "--fixed velocity"),
    ("fixed-nan", run("--fixed", "velocity=nan"), "--fixed velocity"),
    ("fixed-inf", run("--fixed", "velocity=inf"), "--fixed velocity"),
    ("fixed-empty", run("--fixed", "velocity="), "--fixed velocity"),
    ("fixed-comma", run("--fixed", "velocity=,"), "--fixed velocity"),
    ("fixed-text", run("--fixed", "velocity=abc"), "--fixed velocity"),
    ("fixed-no-equals", run("--fixed", "velocity"), "--fixed"),
    ("fixed-empty-brackets", run("--fixed", "velocity=[]"), "--fixed velocity"),
    ("fixed-name-path", run("--fixed", "../v=1"), "fixed.../v"),
    ("fixed-unknown-input", run("--fixed", "velocty=2"), "fixed.velocty"),
    ("random-bad-std", run("--random", "x=normal:1.0:-0.2"), "random.x.std"),
    ("random-nan-mean", run("--random", "x=normal:nan:0.2"), "random.x.mean"),
    ("random-inf-std", run("--random", "x=normal:1:inf"), "random.x.std"),
    ("random-unknown-dist", run("--random", "x=foo:1:2"), "random.x"),
    ("random-too-few", run("--random", "x=normal:1.0"), "random.x"),
    ("random-uniform-reversed", run("--random", "x=uniform:3:1"), "random.x.upper"),
    ("random-not-input", run("--random", "z=normal:1:1"), "random.z"),
    # names that become paths
    ("study-name-dotdot", run("-O", 'study.name="../../ESCAPED"'), "study.name"),
    ("study-name-absolute", run("-O", 'study.name="/tmp/ESCAPED"'), "study.name"),
    ("study-name-slash", run("-O", 'study.name="a/b"'), "study.name"),
    ("study-name-dots", run("-O", 'study.name=".."'), "study.name"),
    ("study-name-empty", run("-O", 'study.name=""'), "study.name"),
    ("study-name-number", run("-O", "study.name=5"), "study.name"),
    ("label-dotdot", run("-O", 'surrogate.0.label="../../ESC"'), "surrogate[0].label"),
    ("label-inner-dotdot", run("-O", 'surrogate.0.label="x/../../../ESC"'), "surrogate[0].label"),
    ("label-hidden", run("-O", 'surrogate.0.label=".hidden"'), "surrogate[0].label"),
    ("label-dash", run("-O", 'surrogate.0.label="-rf"'), "surrogate[0].label"),
    ("label-empty", run("-O", 'surrogate.0.label=""'), "surrogate[0].label"),
    ("label-full", run("-O", 'surrogate.0.label="full"'), "surrogate[0].label"),
    ("label-too-long", run("-O", f'surrogate.0.label="{"a" * 101}"'), "surrogate[0].label"),
    ("output-name-path", run("-O", 'outputs.names=["../y"]'), "outputs.names"),
    ("output-name-unknown", run("--output", "z"), "outputs.names"),
    ("levels-key-path", run("-O", 'outputs.levels={"../y" = [1.0]}'), "outputs.levels"),
    # surrogate parameters, checked when the study is read
    ("cv-1000", run("-O", "surrogate.0.cross_validation=1000"), "cross_validation"),
    ("cv-1", run("-O", "surrogate.0.cross_validation=1"), "cross_validation"),
    ("cv-text", run("-O", 'surrogate.0.cross_validation="maybe"'), "cross_validation"),
    ("surrogate-typo", run(surrogate="core-pol"), "surrogate.core-pol"),
    ("pce-degree-negative", run("-O", "surrogate.0.params.degree=-1", surrogate="pce"), "degree"),
    ("pce-degree-text", run("-O", 'surrogate.0.params.degree="x"', surrogate="pce"), "degree"),
    ("pce-degree-fraction", run("-O", "surrogate.0.params.degree=2.5", surrogate="pce"), "degree"),
    ("pce-degree-huge", run("-O", "surrogate.0.params.degree=1000", surrogate="pce"), "degree"),
    ("pce-unknown-param", run("-O", "surrogate.0.params.degre=2", surrogate="pce"), "degre"),
    ("gp-kernel", run("-O", 'surrogate.0.params.kernel="nosuch"', surrogate="gp"), "kernel"),
    ("gp-nugget", run("-O", "surrogate.0.params.nugget=-1", surrogate="gp"), "nugget"),
    # models, samplers, plugins
    ("model-typo", run("--model", "core-stpe"), "model.name"),
    ("mc-sampler-typo", run("--mc-sampler", "nosuch"), "monte_carlo.sampler"),
    ("design-sampler-typo", run("--design", "nosuch"), "design.sampler"),
    ("override-typo", run("-O", "monte_carlo.sise=3"), "monte_carlo.sise"),
    ("override-no-equals", run("-O", "monte_carlo.size"), "--override"),
    ("override-top-key", run("-O", "nosuch.x=1"), "--override"),
    ("reference-too-many", run("-O", "monte_carlo.reference=1000"), "monte_carlo.reference"),
    ("bins-0", run("-O", "outputs.bins=0"), "outputs.bins"),
    ("bins-1e9", run("-O", "outputs.bins=1000000000"), "outputs.bins"),
    ("quantile-2", run("-O", "outputs.quantiles=[2.0]"), "outputs.quantiles"),
    ("quantile-nan", run("-O", "outputs.quantiles=[nan]"), "outputs.quantiles"),
    ("confidence-1", run("-O", "outputs.confidence=1.0"), "outputs.confidence"),
    ("confidence-nan", run("-O", "outputs.confidence=nan"), "outputs.confidence"),
    ("deterministic-text", run("-O", 'outputs.deterministic="no"'), "outputs.deterministic"),
    ("figures-text", run("-O", 'run.figures="yes"'), "run.figures"),
    ("no-random", ["run", "--model", "core-step"], "random"),
    ("no-model", ["run"], "model.name"),
    ("unknown-flag", ["run", "--bogus-flag"], "--bogus-flag"),
    # eval / describe
    ("set-empty-entry", ["eval", "core-step", "--set", "velocity=27,,28"], "--set velocity"),
    ("set-open-bracket", ["eval", "core-step", "--set", "velocity=[27"], "--set velocity"),
    ("set-nan", ["eval", "core-step", "--set", "x=nan"], "--set x"),
    ("set-overflow", ["eval", "core-step", "--set", "x=1e400"], "--set x"),
    ("set-text", ["eval", "core-step", "--set", "x=abc"], "--set x"),
    ("set-below-range", ["eval", "core-step", "--set", "x=-1"], "inputs.x"),
    ("set-unknown-input", ["eval", "core-step", "--set", "nosuch=1"], "inputs.nosuch"),
    ("eval-model-typo", ["eval", "core-stpe"], "MODEL"),
    ("eval-option-typo", ["eval", "core-step", "--option", "fail_abov=1"], "fail_abov"),
    ("eval-non-finite", ["eval", "core-step", "--option", "fail_above=0.5"], "outputs"),
    ("describe-set-empty", ["describe", "core-step", "--set", "velocity="], "--set velocity"),
    ("describe-option", ["describe", "hopf", "--option", "dt=0"], "dt"),
    # sample
    ("sample-n-1e12", ["sample", "lhs", "--random", "a=normal:0:1", "-n", BIG], "-n"),
    ("sample-n-1e30", ["sample", "lhs", "--random", "a=normal:0:1", "-n", HUGE], "-n"),
    ("sample-n-0", ["sample", "lhs", "--random", "a=normal:0:1", "-n", "0"], "-n"),
    ("sample-n-negative", ["sample", "lhs", "--random", "a=normal:0:1", "-n", "-3"], "-n"),
    ("sample-n-text", ["sample", "lhs", "--random", "a=normal:0:1", "-n", "abc"], "-n"),
    ("sample-n-missing", ["sample", "core-normal", "--random", "a=normal:0:1"], "-n"),
    (
        "sample-seed-negative",
        ["sample", "lhs", "--random", "a=uniform:0:1", "-n", "4", "--seed", "-1"],
        "--seed",
    ),  # fmt: skip
    ("sample-no-random", ["sample", "lhs", "-n", "4"], "--random"),
    ("sample-bad-random", ["sample", "lhs", "--random", "a=normal:0:-1", "-n", "4"], "random.a"),
    (
        "sample-param-typo",
        ["sample", "lhs", "--random", "a=uniform:0:1", "-n", "4", "--param", "nosuch=1"],
        "nosuch",
    ),  # fmt: skip
    ("sample-typo", ["sample", "lsh", "--random", "a=uniform:0:1", "-n", "4"], "sampler"),
    ("report-missing", ["report", "/nonexistent/dir"], "/nonexistent/dir/results.json"),
]

TOML = [
    ("toml-not-utf8", b"[study]\nname = '\xff\xfe'\n", "study"),
    ("toml-latin1", "[study]\nname = 'caf\u00e9'\n".encode("latin-1"), "study"),
    ("toml-syntax", "[model\nname = 'x'", "study"),
    ("toml-mc-size-1e30", study(("monte_carlo.size", 10**30)), "monte_carlo.size"),
    ("toml-empty", "", "model.name"),
    ("toml-name-dotdot", study(("study.name", "../../ESCAPED")), "study.name"),
    ("toml-name-absolute", study(("study.name", "/tmp/ESCAPED")), "study.name"),
    ("toml-name-slash", study(("study.name", "a/b")), "study.name"),
    ("toml-name-backslash", study(("study.name", "a\\b")), "study.name"),
    ("toml-name-newline", study(("study.name", "a\nb")), "study.name"),
    ("toml-name-number", study(("study.name", 5)), "study.name"),
    ("toml-label-dotdot", study(("surrogate.0.label", "../../ESC")), "label"),
    ("toml-label-inner", study(("surrogate.0.label", "x/../../../ESC")), "label"),
    ("toml-label-space", study(("surrogate.0.label", "a b")), "label"),
    ("toml-label-number", study(("surrogate.0.label", 3)), "label"),
    ("toml-label-twice", study(("surrogate", [{"name": "core-poly"}, {"name": "core-poly"}])),
     "surrogate.label"),  # fmt: skip
    ("toml-levels-nan", study(("outputs.levels", [nan])), "outputs.levels"),
    ("toml-levels-inf", study(("outputs.levels", [inf])), "outputs.levels"),
    ("toml-levels-text", study(("outputs.levels", ["high"])), "outputs.levels"),
    ("toml-levels-table-nan", study(("outputs.levels", {"y": [nan]})), "outputs.levels.y"),
    ("toml-levels-unknown-output", study(("outputs.levels", {"z": [1.0]})), "outputs.levels.z"),
    ("toml-output-names-path", study(("outputs.names", ["../../y"])), "outputs.names"),
    ("toml-output-names-empty", study(("outputs.names", [])), "outputs.names"),
    ("toml-fixed-nan", study(("fixed.velocity", nan)), "fixed.velocity"),
    ("toml-fixed-sweep-inf", study(("fixed.velocity", [1.0, inf])), "fixed.velocity"),
    ("toml-fixed-repeated", study(("fixed.velocity", [1.0, 1.0])), "fixed.velocity"),
    ("toml-fixed-empty-sweep", study(("fixed.velocity", [])), "fixed.velocity"),
    ("toml-fixed-text", study(("fixed.velocity", "fast")), "fixed.velocity"),
    ("toml-fixed-name-path", study(("fixed", {"../v": 1.0})), "fixed.../v"),
    ("toml-fixed-also-random", study(("fixed.x", 1.0)), "fixed.x"),
    ("toml-cv-1000", study(("surrogate.0.cross_validation", 1000)), "cross_validation"),
    ("toml-cv-true", study(("surrogate.0.cross_validation", True)), "cross_validation"),
    ("toml-cv-float", study(("surrogate.0.cross_validation", 2.5)), "cross_validation"),
    ("toml-gp-kernel", sur("gp", kernel="nosuch"), "surrogate.gp.params.kernel"),
    ("toml-gp-restarts", sur("gp", n_restarts_optimizer=1.5), "n_restarts_optimizer"),
    ("toml-gp-seed", sur("gp", random_state="x"), "random_state"),
    ("toml-pce-degree-negative", sur("pce", degree=-1), "surrogate.pce.params.degree"),
    ("toml-pce-degree-text", sur("pce", degree="x"), "surrogate.pce.params.degree"),
    ("toml-pce-degree-bool", sur("pce", degree=True), "surrogate.pce.params.degree"),
    ("toml-pce-q-norm-0", sur("pce", q_norm=0.0), "q_norm"),
    ("toml-pce-q-norm-2", sur("pce", q_norm=2.0), "q_norm"),
    ("toml-pce-method", sur("pce", method="magic"), "method"),
    ("toml-pce-sparse", sur("pce", sparse="nope"), "sparse"),
    ("toml-pce-quadrature", sur("pce", quadrature_order=-1), "quadrature_order"),
    ("toml-pce-distributions", sur("pce", distributions=3), "distributions"),
    ("toml-quadratic-degree-negative", sur("quadratic", degree=-1), "degree"),
    ("toml-quadratic-degree-fraction", sur("quadratic", degree=2.5), "degree"),
    ("toml-quadratic-unknown", sur("quadratic", order=2), "order"),
    ("toml-two-region-threshold-nan", sur("two-region-quadratic", threshold=nan), "threshold"),
    ("toml-two-region-fraction-0", sur("two-region-quadratic", threshold_fraction=0.0),
     "threshold_fraction"),  # fmt: skip
    ("toml-two-region-fraction-2", sur("two-region-quadratic", threshold_fraction=2.0),
     "threshold_fraction"),  # fmt: skip
    ("toml-two-region-anchor", sur("two-region-quadratic", anchor_weight=-1.0), "anchor_weight"),
    ("toml-two-region-anchor2", sur("two-region-quadratic", anchor_region2="no"),
     "anchor_region2"),  # fmt: skip
    ("toml-two-region-grid-1", sur("two-region-quadratic", n_grid=1), "n_grid"),
    ("toml-two-region-grid-huge", sur("two-region-quadratic", n_grid=10**9), "n_grid"),
    ("toml-cs-boundary", sur("change-surface", boundary="spline"), "boundary"),
    ("toml-cs-classifier", sur("change-surface", classifier="tree"), "classifier"),
    ("toml-cs-classifier-degree", sur("change-surface", classifier_degree=0),
     "classifier_degree"),  # fmt: skip
    ("toml-cs-C", sur("change-surface", C=0.0), "surrogate.change-surface.params.C"),
    ("toml-cs-region-models", sur("change-surface", region_models=3), "region_models"),
    ("toml-cs-region-models-3", sur("change-surface", region_models=["a", "b", "c"]),
     "region_models"),  # fmt: skip
    ("toml-cs-region-params", sur("change-surface", region_params=3), "region_params"),
    ("toml-surrogate-unknown", sur("nosuch"), "surrogate.nosuch"),
    ("toml-mc-size-1e12", study(("monte_carlo.size", 10**12)), "monte_carlo.size"),
    ("toml-mc-size-fraction", study(("monte_carlo.size", 2.5)), "monte_carlo.size"),
    ("toml-mc-reference-negative", study(("monte_carlo.reference", -1)), "monte_carlo.reference"),
    ("toml-mc-seed-negative", study(("monte_carlo.seed", -1)), "monte_carlo.seed"),
    ("toml-design-size-1e12", study(("design.size", 10**12)), "design.size"),
    ("toml-design-seed-fraction", study(("design.seed", 1.5)), "design.seed"),
    ("toml-design-missing", study(drop=("design",)), "design"),
    ("toml-run-batch-0", study(("run.batch_size", 0)), "run.batch_size"),
    ("toml-run-workers-text", study(("run.workers", "four")), "run.workers"),
    ("toml-random-empty", study(("random", {})), "random"),
    ("toml-unknown-top-key", study(("desgn", {})), "desgn"),
    ("toml-model-not-table", study(("model", "core-step")), "model"),
    ("toml-hopf-t-end", study(("model", {"name": "hopf", "options": {"t_end": 1e12}})),
     "model.options.t_end"),  # fmt: skip
    ("toml-hopf-dt", study(("model", {"name": "hopf", "options": {"dt": 1e-12}})),
     "model.options.t_end"),  # fmt: skip
    ("toml-dw-n-chordwise", study(("model", {"name": "delta-wing",
                                             "options": {"n_chordwise": 2.7}})), "n_chordwise"),
    ("toml-dw-mesh", study(("model", {"name": "delta-wing", "options": {"mesh": 2.5}})), "mesh"),
    ("toml-dw-record-history", study(("model", {"name": "delta-wing",
                                                "options": {"record_history": "no"}})),
     "record_history"),
    ("toml-dw-compute-flutter", study(("model", {"name": "delta-wing",
                                                 "options": {"compute_flutter": "maybe"}})),
     "compute_flutter"),
    ("toml-dw-sim-time-inf", study(("model", {"name": "delta-wing",
                                              "options": {"sim_time": inf}})), "sim_time"),
    ("toml-dw-sim-time-1e6", study(("model", {"name": "delta-wing",
                                              "options": {"sim_time": 1e6}})), "max_steps"),
    ("toml-dw-dt-factor", study(("model", {"name": "delta-wing",
                                           "options": {"dt_factor": 1e9}})), "dt_factor"),
]  # fmt: skip

OPTIONS = [
    ("hopf", "t_end=1e12", "t_end"),
    ("hopf", "dt=1e-12", "max_steps"),
    ("hopf", "dt=0", "dt"),
    ("hopf", "dt=-1", "dt"),
    ("hopf", "t_end=inf", "t_end"),
    ("hopf", "t_end=nan", "t_end"),
    ("hopf", "growth=abc", "growth"),
    ("hopf", "variant=transcritical", "variant"),
    ("hopf", "max_steps=0", "max_steps"),
    ("hopf", "max_steps=2.5", "max_steps"),
    ("hopf", "r0=true", "r0"),
    ("hopf", "frequency=[1]", "frequency"),
    ("hopf", "dt=10", "dt"),
    ("ishigami", "a=abc", "a"),
    ("ishigami", "a=nan", "a"),
    ("ishigami", "b=inf", "b"),
    ("ishigami", "b=true", "b"),
    ("jump", "dim=1", "dim"),
    ("jump", "dim=2.5", "dim"),
    ("jump", "dim=abc", "dim"),
    ("jump", "dim=1e9", "dim"),
    ("jump", "a=0", "model.jump.a"),
    ("jump", "height=nan", "height"),
    ("jump", "exponents=[1.0]", "exponents"),
    ("jump", "exponents=abc", "exponents"),
    ("jump", "means=[1.0, -1.0]", "means"),
    ("delta-wing", "n_chordwise=2.7", "n_chordwise"),
    ("delta-wing", "mesh=2.5", "mesh"),
    ("delta-wing", 'record_history="no"', "record_history"),
    ("delta-wing", "record_history=1", "record_history"),
    ("delta-wing", 'compute_flutter="maybe"', "compute_flutter"),
    ("delta-wing", "sim_time=inf", "sim_time"),
    ("delta-wing", "sim_time=1e6", "max_steps"),
    ("delta-wing", "sim_time=-1", "sim_time"),
    ("delta-wing", "dt_factor=1e9", "dt_factor"),
    ("delta-wing", "dt_factor=0", "dt_factor"),
    ("delta-wing", "n_spanwise=abc", "n_spanwise"),
    ("delta-wing", "n_spanwise=1e9", "n_spanwise"),
    ("delta-wing", "n_out_of_plane=0", "n_out_of_plane"),
    ("delta-wing", "inplane=half", "inplane"),
    ("delta-wing", "max_subiterations=-1", "max_subiterations"),
    ("delta-wing", "damping_ratio=1.5", "damping_ratio"),
    ("delta-wing", "air_density=-1", "air_density"),
    ("delta-wing", "rms_fraction=0", "rms_fraction"),
    ("delta-wing", "poisson=0.7", "poisson"),
    ("delta-wing", "wake_chords=0", "wake_chords"),
    ("delta-wing", "initial_disturbance=nan", "initial_disturbance"),
    ("delta-wing", "max_steps=0", "max_steps"),
    ("delta-wing", "n_spanwise_typo=3", "n_spanwise_typo"),
]
ENV = [
    ("UQCORE_DELTAWING_THREADS", "abc"),
    ("UQCORE_DELTAWING_THREADS", "0"),
    ("UQCORE_DELTAWING_THREADS", "-3"),
    ("UQCORE_DELTAWING_THREADS", "1.5"),
]

STORE = [
    ("row-bad-json", "UPDATE evaluations SET outputs = '{bad' WHERE rowid = 1", "evaluations.sqlite"),
    ("row-null-outputs", "UPDATE evaluations SET outputs = 'null' WHERE rowid = 1", "evaluations.sqlite"),
    ("row-list-outputs", "UPDATE evaluations SET outputs = '[1, 2]' WHERE rowid = 1", "evaluations.sqlite"),
    ("row-text-output", """UPDATE evaluations SET outputs = '{"y": "abc"}' WHERE rowid = 1""",
     "evaluations.sqlite"),
    ("row-bool-output", """UPDATE evaluations SET outputs = '{"y": true}' WHERE rowid = 1""",
     "evaluations.sqlite"),
    ("row-deep-json", "UPDATE evaluations SET outputs = '" + "[" * 100000 + "' WHERE rowid = 1",
     "evaluations.sqlite"),
    ("row-blob-outputs", "UPDATE evaluations SET outputs = x'ff00' WHERE rowid = 1", "evaluations.sqlite"),
    ("row-text-seconds", "UPDATE evaluations SET seconds = 'abc' WHERE rowid = 1", "evaluations.sqlite"),
    ("row-negative-seconds", "UPDATE evaluations SET seconds = -1 WHERE rowid = 1", "evaluations.sqlite"),
    ("row-blob-failure", "UPDATE evaluations SET failure = x'ff' WHERE rowid = 1", "evaluations.sqlite"),
    ("meta-other-study", "UPDATE meta SET value = 'x' WHERE key = 'study_hash'", "--resume"),
    ("meta-schema", "UPDATE meta SET value = '999' WHERE key = 'schema_version'", "evaluations.sqlite"),
    ("no-meta-table", "DROP TABLE meta", "evaluations.sqlite"),
    ("no-evaluations-table", "DROP TABLE evaluations", "evaluations.sqlite"),
]  # fmt: skip

STORE_FILES = [
    ("store-garbage", b"garbage" * 1000),
    ("store-truncated-header", b"SQLite format 3\x00" + b"\x00" * 50),
]


def _surrogate_corpus() -> list[str]:
    from test_surrogate_files import CORPUS

    return sorted(CORPUS)


CASES: list[tuple[str, str, object, str]] = [
    *[(f"cli:{i}", "cli", args, needle) for i, args, needle in CLI],
    *[(f"toml:{i}", "toml", raw, needle) for i, raw, needle in TOML],
    *[(f"option:{m}:{o}", "option", (m, o), needle) for m, o, needle in OPTIONS],
    *[(f"env:{k}={v}", "env", (k, v), k) for k, v in ENV],
    *[(f"store:{i}", "store", sql, needle) for i, sql, needle in STORE],
    *[(f"store-file:{i}", "store-file", data, "evaluations.sqlite") for i, data in STORE_FILES],
    *[(f"surrogate:{n}", "surrogate", n, "surrogate") for n in _surrogate_corpus()],
]


def test_the_suite_has_at_least_150_cases_of_every_kind():
    kinds = {kind for _, kind, _, _ in CASES}
    assert kinds == {"cli", "toml", "option", "env", "store", "store-file", "surrogate"}
    assert len(CASES) >= 150
    assert len({name for name, *_ in CASES}) == len(CASES)


def uq(capsys, args) -> tuple[int, str, str]:
    return run_uq(capsys, *args)


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    """A finished step study whose store the store cases damage (one copy per case)."""
    import _core_plugin

    _core_plugin.install()
    out = tmp_path_factory.mktemp("finished") / "o"
    try:
        main([*run(), "--out", str(out)])
    except SystemExit as exc:
        assert not exc.code
    return out


def _load_through_cli(path: Path) -> None:
    _guarded(Surrogate.load)(path)


@pytest.mark.parametrize("name, kind, payload, needle", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_naming_the_field_and_exit_2(
    name, kind, payload, needle, capsys, tmp_path, monkeypatch, request
):
    monkeypatch.chdir(tmp_path)  # nothing may be written outside tmp_path
    out = tmp_path / "o"
    if kind == "cli":
        args = [*payload, "--out", out] if payload[:1] == ["run"] else payload
        rc, stdout, err = uq(capsys, args)
    elif kind == "toml":
        path = tmp_path / "study.toml"
        if isinstance(payload, bytes):
            path.write_bytes(payload)
        elif isinstance(payload, str):
            path.write_text(payload)
        else:
            path.write_text(dumps_toml(payload))
        rc, stdout, err = uq(capsys, ["run", path, "--out", out, "-q"])
    elif kind == "option":
        model, option = payload
        rc, stdout, err = uq(capsys, ["eval", model, "--option", option])
    elif kind == "env":
        monkeypatch.setenv(*payload)
        rc, stdout, err = uq(capsys, ["eval", "delta-wing"])
    elif kind in ("store", "store-file"):
        src = request.getfixturevalue("finished_run")
        shutil.copytree(src, out)
        store = out / "evaluations.sqlite"
        if kind == "store":
            conn = sqlite3.connect(store)
            with conn:
                conn.execute(payload)
            conn.close()
        else:
            for extra in out.glob("evaluations.sqlite-*"):
                extra.unlink()
            store.write_bytes(payload)
        rc, stdout, err = uq(capsys, [*run(), "--out", out, "--resume"])
    else:
        from test_surrogate_files import CORPUS

        content = CORPUS[payload]
        path = tmp_path / "s.json"
        if isinstance(content, bytes):
            path.write_bytes(content)
        elif isinstance(content, str):
            path.write_text(content)
        else:
            import json

            path.write_text(json.dumps(content))
        try:
            _load_through_cli(path)
            rc = 0
        except typer.Exit as exc:
            rc = exc.exit_code
        stdout, err = capsys.readouterr()
    assert rc == 2, (stdout, err)
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    assert needle in err, err
    assert not (tmp_path.parent / "ESCAPED").exists() and not (tmp_path / "results").exists()
