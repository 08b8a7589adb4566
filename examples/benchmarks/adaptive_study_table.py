"""Surrogate against full Monte Carlo, per speed and level, from runs of ``uq run``.

For each method of each run directory (a study with a full-model reference): the error
``|P_surrogate(out > L) - P_full(out > L)|`` per case and level and its maximum, and the
coverage of ``P_full`` by the surrogate's own interval (``surrogate_ci``) with its mean
width. Prints Markdown tables (the ones in docs/adaptive.md).

Run:  uq run examples/attar_dowell_1d_adaptive.toml --out RUN1 -q
      python examples/benchmarks/adaptive_study_table.py RUN1 [RUN2 ...] [--output rms_tip]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from uqcore.study.results import read_results


def rows(run_dir: Path, output: str | None) -> tuple[list[str], list[list[str]]]:
    """The header and one row per surrogate method of a run."""
    res = read_results(run_dir)
    output = output or res["outputs"][0]
    cases = res["cases"]
    keys = [
        (c["label"], k) for c in cases for k in c["methods"]["full"]["stats"][output]["exceedance"]
    ]
    header = [
        "method",
        "runs",
        *[f"{lab} P>{k}" for lab, k in keys],
        "max",
        "CI covers",
        "mean CI width",
    ]
    table = []
    for method, entry in cases[0]["methods"].items():
        if method == "full":
            continue
        errors, covered, widths = [], [], []
        for case in cases:
            full = case["methods"]["full"]["stats"][output]
            st = case["methods"][method].get("stats", {}).get(output)
            for k, p_full in full["exceedance"].items():
                if not st:
                    errors.append(float("nan"))
                    continue
                errors.append(abs(st["exceedance"][k] - p_full))
                ci = (st.get("surrogate_ci") or {}).get("exceedance", {}).get(k)
                if ci:
                    covered.append(ci[0] <= p_full <= ci[1])
                    widths.append(ci[1] - ci[0])
        cover = f"{sum(covered)}/{len(covered)}" if covered else "-"
        width = f"{sum(widths) / len(widths):.3f}" if widths else "-"
        table.append([method, str(entry["n_model_evaluations"]),
                      *[f"{e:.3f}" for e in errors], f"**{max(errors):.3f}**", cover, width])  # fmt: skip
    return header, table


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--output")
    args = ap.parse_args()
    for run in args.runs:
        header, table = rows(run, args.output)
        print(f"\n{read_results(run)['study']['study']['name']}\n")
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for row in table:
            print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
