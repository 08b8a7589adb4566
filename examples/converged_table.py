"""The exceedance table of docs/converged.md from two run directories of ``uq run``.

Per speed: the paper-fidelity study's full-model P(rms_tip > 0.4), P(> 0.5); the
converged study's two-region and PCE surrogates at its levels (5000 realizations each);
the converged full-model reference (its first realizations); and the two surrogates on
those same realizations. On stderr: the reference's size and mean thickness and each
surrogate's largest error on it.

Run:  python examples/converged_table.py CONVERGED_RUN PAPER_RUN
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np

METHODS = ("rsm-two-region", "pce")


def exceedance(case: dict, method: str, levels: list[float]) -> list[float]:
    """P(rms_tip > level) of ``method`` in one case of results.json."""
    table = case["methods"][method]["stats"]["rms_tip"]["exceedance"]
    return [table[f"{level:g}"] for level in levels]


def _levels(results: dict) -> list[float]:
    """The study's levels of rms_tip, from the full model's exceedance table."""
    table = results["cases"][0]["methods"]["full"]["stats"]["rms_tip"]["exceedance"]
    return sorted(float(level) for level in table)


def main(converged: Path, paper: Path) -> None:
    conv = json.loads((converged / "results.json").read_text())
    base = json.loads((paper / "results.json").read_text())
    levels, paper_levels = _levels(conv), _levels(base)
    by_speed = {c["swept"]["velocity"]: c for c in base["cases"]}

    def fmt(values: list[float], digits: int = 4) -> str:
        return ", ".join(f"{v:.{digits}f}" for v in values)

    for case in conv["cases"]:
        speed = case["swept"]["velocity"]
        with (converged / case["samples_file"]).open() as f:
            rows = list(csv.DictReader(f))
        full = np.array([float(r["full:rms_tip"] or "nan") for r in rows])
        ran = ~np.isnan(full)
        on_ref = {}
        for m in METHODS:
            pred = np.array([float(r[f"{m}:rms_tip"]) for r in rows])[ran]
            on_ref[m] = [float(np.mean(pred > level)) for level in levels]
            err = np.max(np.abs(pred - full[ran]))
            print(f"{speed:g} m/s {m}: largest error on the reference {err:.2f}", file=sys.stderr)
        h = np.mean([float(r["thickness"]) for r, keep in zip(rows, ran, strict=True) if keep])
        print(
            f"{speed:g} m/s: reference {ran.sum()} runs, mean thickness {h * 1e3:.3f} mm",
            file=sys.stderr,
        )
        print(
            f"| {speed:g} | {fmt(exceedance(by_speed[speed], 'full', paper_levels))} | "
            f"{fmt(exceedance(case, METHODS[0], levels))} | "
            f"{fmt(exceedance(case, METHODS[1], levels))} | "
            f"{fmt(exceedance(case, 'full', levels), 3)} | "
            f"{fmt(on_ref[METHODS[0]], 3)} / {fmt(on_ref[METHODS[1]], 3)} |"
        )


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
