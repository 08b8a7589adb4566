"""Reduced example studies whose statistics are pinned in ``tests/study/reference/``.

The JSON files there were written by the study runner as it was before it was split into
rooms (plan, evaluation, methods, results), so a test can show that the split left every
statistic unchanged. The two delta-wing files were rewritten once afterwards, when the time
march became batch-invariant (fixed 64-sample tiles in every batched product): that moved
the model's outputs, and so the statistics, by at most 1.5e-14 relative, and changed no
count. Each file records the :func:`~uqcore.frozen.numerics_fingerprint` of the machine
that wrote it: there the values must come back bit for bit, elsewhere to round-off.
``python tests/study/reference_studies.py`` rewrites them (only do so on purpose: a change
of the numbers is a change of results; on a new machine, only after checking that the
old files agree to round-off).
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
EXAMPLES = HERE.parents[1] / "examples"
REFERENCE = HERE / "reference"

#: name -> (example file, overrides); each runs in a few seconds serially.
STUDIES: dict[str, tuple[str, list[str]]] = {
    "attar_dowell_1d": (
        "attar_dowell_1d.toml",
        ["monte_carlo.size=300", "fixed.velocity=[23.0, 27.0, 31.0]"],
    ),
    "attar_dowell_2d": (
        "attar_dowell_2d.toml",
        ["monte_carlo.size=200", "fixed.velocity=[25.0, 31.0]"],
    ),
    "hopf": ("hopf_study.toml", ["monte_carlo.size=500"]),
    "ishigami": ("ishigami_study.toml", ["monte_carlo.size=2000"]),
}

#: What of a method's entry is pinned: its statistics and what they were computed from.
METHOD_KEYS = ("kind", "n_model_evaluations", "n_training_points", "n_failed", "stats")


def run_reduced(name: str, out_dir: Path) -> dict[str, Any]:
    """Run the reduced study ``name`` serially into ``out_dir``; its results.json."""
    from uqcore.study import load_study, run_study

    file, overrides = STUDIES[name]
    study = load_study(EXAMPLES / file, overrides).with_run(executor="serial", figures=False)
    run_study(study, out_dir)
    return json.loads((out_dir / "results.json").read_text())


def pinned(results: dict[str, Any]) -> dict[str, Any]:
    """The part of results.json that must not change: per case, the deterministic answer
    and each method's statistics (timings, curves and file names left out)."""
    cases = []
    for case in results["cases"]:
        methods = {
            label: {k: entry[k] for k in METHOD_KEYS if k in entry}
            for label, entry in case["methods"].items()
        }
        cases.append(
            {
                "swept": case["swept"],
                "outputs": case["outputs"],
                "deterministic": case.get("deterministic"),
                "methods": methods,
            }
        )
    return {"outputs": results["outputs"], "cases": cases}


def main() -> None:
    from uqcore.frozen import numerics_fingerprint

    REFERENCE.mkdir(exist_ok=True)
    names = sys.argv[1:] or list(STUDIES)
    for name in names:
        with tempfile.TemporaryDirectory() as tmp:
            data = pinned(run_reduced(name, Path(tmp) / "out"))
        data = {"numerics_fingerprint": numerics_fingerprint(), **data}
        (REFERENCE / f"{name}.json").write_text(json.dumps(data, indent=1) + "\n")
        print(f"wrote {REFERENCE / name}.json")


if __name__ == "__main__":
    main()
