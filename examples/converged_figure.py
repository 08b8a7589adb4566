"""The paper-fidelity and the converged wing side by side: P(rms_tip > level) vs speed, PDFs.

Reads two run directories of ``uq run``: the paper's 1-D study
(``examples/attar_dowell_1d.toml``) and the same study on the converged configuration
(``examples/attar_dowell_converged_1d.toml``). Left: the probability of exceeding each
study's levels against the speed, the paper-fidelity full-model Monte Carlo and the
converged model's surrogates (the paper's two-region quadratic and the PCE, 5000 samples
each), with the converged full-model reference (its first realizations, Wilson 95%
bars). Middle and right: the PDFs of rms_tip at each speed above onset (full model, and
the first surrogate), over each model's own mean-parameter rms at the highest speed, so
the two shapes share an axis.

Run:  python examples/converged_figure.py PAPER_RUN CONVERGED_RUN
      [--out docs/img/converged/converged_vs_paper.png] [--methods rsm-two-region pce]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uqcore.study.results import read_csv, read_results  # noqa: E402

OUT = Path("docs/img/converged/converged_vs_paper.png")
SPEEDS_SHOWN = (27.0, 29.0, 31.0)  # above the mean-parameter onset (25.7 m/s) in both


def exceedance(res: dict, method: str, level: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Speeds, P(rms_tip > level) and its Wilson interval (2, n) for ``method``."""
    u, p, ci = [], [], []
    for case in res["cases"]:
        s = case["methods"][method]["stats"]["rms_tip"]
        key = next(k for k in s["exceedance"] if float(k) == level)
        u.append(case["fixed"]["velocity"])
        p.append(s["exceedance"][key])
        ci.append(s["exceedance_ci"][key])
    return np.asarray(u), np.asarray(p), np.asarray(ci).T


def top_response(res: dict) -> float:
    """The mean-parameter rms_tip at the highest speed (the normalizer of the PDFs)."""
    case = max(res["cases"], key=lambda c: c["fixed"]["velocity"])
    return float(case["deterministic"]["outputs"]["rms_tip"])


def pdfs(ax, run_dir: Path, res: dict, column: str, title: str) -> None:
    """Histogram densities of ``column`` over the normalizer, one line per shown speed."""
    norm = top_response(res)
    bins = np.linspace(0.0, 2.5, 51)
    for case in res["cases"]:
        u = case["fixed"]["velocity"]
        if u not in SPEEDS_SHOWN:
            continue
        y = read_csv(run_dir / case["samples_file"])[column]
        y = y[np.isfinite(y)] / norm
        dens, edges = np.histogram(y, bins=bins, density=True)
        ax.step(edges[:-1], dens, where="post", label=f"U = {u:g} m/s (n = {y.size})")
    ax.set_xlabel(f"rms_tip / {norm:.3g} (mean-parameter rms at 31 m/s)")
    ax.set_ylabel("probability density")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)


def figure(paper: Path, converged: Path, methods: list[str], out: Path) -> Path:
    """Draw the three panels from the two runs into ``out``."""
    rp, rc = read_results(paper), read_results(converged)
    fig, axes = plt.subplots(1, 3, figsize=(15.0, 4.4))
    ax = axes[0]
    curves = [(rp, "paper-fidelity, full MC", "full", "tab:blue")]
    curves += [(rc, f"converged, {m}", m, c) for m, c in zip(methods, ("tab:red", "tab:orange"))]
    for res, name, method_, color in curves:
        for level, ls in zip(res["study"]["outputs"]["levels"], ("-", "--"), strict=True):
            u, p, _ = exceedance(res, method_, level)
            ax.plot(u, p, ls, color=color, marker="o", ms=3, label=f"{name}: level {level:g}")
    for level, marker in zip(rc["study"]["outputs"]["levels"], ("s", "^"), strict=True):
        u, p, ci = exceedance(rc, "full", level)
        n = rc["cases"][0]["methods"]["full"]["stats"]["rms_tip"]["n"]
        ax.errorbar(u, p, yerr=[p - ci[0], ci[1] - p], fmt=marker, color="k", ms=4, capsize=2,
                    mfc="none", label=f"converged, full model (n = {n}): level {level:g}")  # fmt: skip
    ax.set_xlabel("U (m/s)")
    ax.set_ylabel("P(rms_tip > level)")
    lv = [" / ".join(f"{x:g}" for x in r["study"]["outputs"]["levels"]) for r in (rp, rc)]
    ax.set_title(f"exceedance: paper-fidelity levels {lv[0]}, converged {lv[1]}", fontsize=9)
    ax.legend(fontsize=7)
    pdfs(axes[1], paper, rp, "full:rms_tip", "paper-fidelity wing: full-model Monte Carlo")
    pdfs(axes[2], converged, rc, f"{methods[0]}:rms_tip", f"converged wing: {methods[0]} surrogate")
    axes[2].set_ylim(axes[1].get_ylim())
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("paper", type=Path, help="run directory of attar_dowell_1d.toml")
    ap.add_argument("converged", type=Path, help="run directory of attar_dowell_converged_1d")
    ap.add_argument("--methods", nargs="+", default=["rsm-two-region", "pce"],
                    help="converged surrogates: exceedance of each, PDFs of the first")  # fmt: skip
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    print(figure(args.paper, args.converged, args.methods, args.out))


if __name__ == "__main__":
    main()
