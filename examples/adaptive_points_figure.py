"""Where the adaptive runs land: one panel per case, training points coloured by round.

One random input (Fig. 3 of Attar & Dowell 2006): the output against the input, the full
model's Monte Carlo sample in grey, each method's surrogate through the mean, the levels
dashed, and the adaptive design's points, the initial design as open circles, then one
colour per round. Two random inputs (Figs. 4-6): the input plane, the Monte Carlo points
coloured by the full model's output, the runs marked the same way. Reads a run directory
of ``uq run`` (results.json and the samples CSV files).

Run:  python examples/adaptive_points_figure.py RUN_DIR [--methods LABEL ...]
      [--output rms_tip] [--out FIGURE.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uqcore.study.results import read_csv, read_results  # noqa: E402

MARKERS = ("o", "s", "^", "D", "v")


def adaptive_methods(case: dict) -> list[str]:
    """Labels of the methods with an adaptive design in ``case``."""
    return [m for m, e in case["methods"].items() if "adaptive_design" in e]


def draw_case(ax, run_dir: Path, case: dict, methods: list[str], output: str, levels) -> None:
    """One case: the full model's sample, and each method's runs coloured by round."""
    samples = read_csv(run_dir / case["samples_file"])
    names = [p for p in case["methods"][methods[0]]["training"]["inputs"]]
    full = samples.get(f"full:{output}")
    cmap = plt.get_cmap("viridis")
    n_rounds = max(case["methods"][m]["adaptive_design"]["n_rounds"] for m in methods)
    scale = [1e3 if n == "thickness" else 1e-9 if n == "youngs_modulus" else 1.0 for n in names]
    unit = {"thickness": " (mm)", "youngs_modulus": " (GPa)"}
    if len(names) == 1:
        x = samples[names[0]] * scale[0]
        if full is not None:
            ax.plot(x, full, ".", color="0.75", ms=2, label="full model (MC)", zorder=1)
        for L in levels:
            ax.axhline(L, color="k", ls="--", lw=0.7, zorder=1)
    else:
        x, z = samples[names[0]] * scale[0], samples[names[1]] * scale[1]
        if full is not None:
            sc = ax.scatter(x, z, c=full, s=2, cmap="Greys", zorder=1)
            plt.colorbar(sc, ax=ax, label=f"full {output}")
    for k, m in enumerate(methods):
        entry = case["methods"][m]
        tr = entry["training"]
        rounds = np.asarray(tr["round"])
        xi = np.asarray(tr["inputs"][names[0]]) * scale[0]
        yi = (np.asarray(tr["outputs"][output]) if len(names) == 1
              else np.asarray(tr["inputs"][names[1]]) * scale[1])  # fmt: skip
        marker = MARKERS[k % len(MARKERS)]
        if len(names) == 1 and output in entry.get("curves", {}):
            c = entry["curves"][output][names[0]]
            ax.plot(np.asarray(c["x"]) * scale[0], c["y"], lw=1, label=f"{m}", zorder=2)
        first = rounds == 0
        ax.scatter(xi[first], yi[first], facecolors="none", edgecolors="k", marker=marker, s=40,
                   label=f"{m}: initial", zorder=3)  # fmt: skip
        later = ~first
        if later.any():
            ax.scatter(xi[later], yi[later], c=rounds[later], cmap=cmap, vmin=1,
                       vmax=max(n_rounds, 1), marker=marker, s=50, edgecolors="k",
                       label=f"{m}: rounds 1-{int(rounds.max())}", zorder=4)  # fmt: skip
            for xv, yv, r in zip(xi[later], yi[later], rounds[later]):
                ax.annotate(str(int(r)), (xv, yv), textcoords="offset points", xytext=(4, 4),
                            fontsize=7)  # fmt: skip
    ax.set_title(case["label"] or "study", fontsize=9)
    ax.set_xlabel(names[0] + unit.get(names[0], ""))
    ax.set_ylabel(output if len(names) == 1 else names[1] + unit.get(names[1], ""))


def figure(run_dir: Path, methods: list[str] | None, output: str | None, out: Path) -> Path:
    """Draw every case of the run in ``run_dir`` into ``out``."""
    res = read_results(run_dir)
    output = output or res["outputs"][0]
    cases = res["cases"]
    methods = methods or adaptive_methods(cases[0])
    if not methods:
        raise SystemExit(f"no method with an adaptive design in {run_dir}")
    levels = res["study"]["outputs"]["levels"]
    levels = levels.get(output, []) if isinstance(levels, dict) else levels
    n = len(cases)
    cols = min(n, 3 if len(cases[0]["methods"][methods[0]]["training"]["inputs"]) == 1 else 2)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.0 * rows), squeeze=False)
    for ax, case in zip(axes.flat, cases):
        draw_case(ax, run_dir, case, methods, output, levels)
    for ax in axes.flat[n:]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower right", fontsize=8, ncol=1)
    fig.suptitle(f"{res['study']['study']['name']}: where the adaptive runs land", fontsize=11)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--methods", nargs="*", help="method labels (default: every adaptive one)")
    ap.add_argument("--output", help="output (default: the first analysed)")
    ap.add_argument("--out", type=Path, help="PNG (default: RUN_DIR/adaptive_points.png)")
    args = ap.parse_args()
    out = args.out or args.run_dir / "adaptive_points.png"
    print(figure(args.run_dir, args.methods, args.output, out))


if __name__ == "__main__":
    main()
