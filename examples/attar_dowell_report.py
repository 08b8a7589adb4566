"""Figures and table of the Attar & Dowell (2006) reproduction from two study results.

Reads the output directories of ``examples/attar_dowell_1d.toml`` and
``examples/attar_dowell_2d.toml`` and writes the project's counterparts of the paper's
figures (Fig. 1, Fig. 3, Figs. 4-6, Figs. 7-16, Fig. 17) as PNG files, plus a Markdown
table (mean, std, P(rms > level) with its 95% Wilson interval, KS distance to the full
Monte Carlo, full-model runs, seconds) and the cost ratio full MCS / two-region RSM::

    .venv/bin/python examples/attar_dowell_report.py results/attar_dowell_1d \
        results/attar_dowell_2d

writes them into ``results/attar_dowell_1d/reproduction/`` (``--out DIR`` elsewhere, and
``--table FILE`` the table; the figures of ``docs/reproduction.md`` were made with
``--out docs/img/reproduction``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uqcore.study.naming import path_under  # noqa: E402
from uqcore.study.results import (  # noqa: E402
    RESULTS_NAME,
    method_timings,
    read_csv,
    read_results,
)

OUTPUT = "rms_tip"
RSM = "rsm-two-region"
ONE = "rsm-one-region"
SPEEDS_FIG3 = (23.0, 27.0, 31.0)


def _cases(results: dict) -> dict[float, dict]:
    return {float(c["fixed"]["velocity"]): c for c in results["cases"]}


def _samples(run_dir: Path, case: dict) -> dict[str, np.ndarray]:
    return read_csv(path_under(run_dir, case["samples_file"]))


def _training(run_dir: Path, case: dict) -> dict[str, np.ndarray]:
    return read_csv(path_under(run_dir, case["training_file"]))


def figure_1(run_dir: Path, results: dict, out: Path, speed: float = 29.0) -> Path:
    """One- vs two-region fit through the training points (the paper's Fig. 1)."""
    case = _cases(results)[speed]
    s, t = _samples(run_dir, case), _training(run_dir, case)
    fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
    ax.plot(
        s["thickness"] * 1e3, s[f"full:{OUTPUT}"], ".", ms=2, color="0.6", label="full model (MCS)"
    )
    for label, style in ((ONE, "C1-"), (RSM, "C0-")):
        curve = case["methods"][label]["curves"][OUTPUT]["thickness"]
        ax.plot(np.asarray(curve["x"]) * 1e3, curve["y"], style, label=label)
    ax.plot(t["thickness"] * 1e3, t[OUTPUT], "ko", mfc="none", ms=7, label="training runs")
    ax.set(
        xlabel="thickness (mm)",
        ylabel="rms tip deflection / h",
        title=f"One- vs two-region fit, U = {speed:g} m/s",
    )
    ax.legend(fontsize="small")
    path = out / "fig01_one_vs_two_region.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def figure_3(run_dir: Path, results: dict, out: Path) -> Path:
    """rms vs thickness at 23, 27, 31 m/s: full MCS and two-region RSM (the paper's Fig. 3)."""
    cases = _cases(results)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharey=True, layout="constrained")
    for ax, speed in zip(axes, SPEEDS_FIG3):
        case = cases[speed]
        s, t = _samples(run_dir, case), _training(run_dir, case)
        ax.plot(
            s["thickness"] * 1e3,
            s[f"full:{OUTPUT}"],
            "o",
            ms=2,
            color="0.55",
            label="full MCS (5000)",
        )
        ax.plot(
            s["thickness"] * 1e3,
            s[f"{RSM}:{OUTPUT}"],
            ".",
            ms=1.5,
            color="C0",
            label="two-region RSM",
        )
        ax.plot(t["thickness"] * 1e3, t[OUTPUT], "k^", ms=6, label="training runs")
        ax.set(title=f"U = {speed:g} m/s", xlabel="thickness (mm)")
    axes[0].set_ylabel("rms tip deflection / h")
    axes[0].legend(fontsize="small")
    path = out / "fig03_rms_vs_thickness.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def figures_4_6(run_dir: Path, results: dict, out: Path) -> list[Path]:
    """rms over the (h, E) plane with the fitted change line (the paper's Figs. 4-6)."""
    paths = []
    cases = _cases(results)
    h_mean = results["random"][0]["mean"]
    e_mean = results["random"][1]["mean"]
    for number, speed in zip((4, 5, 6), SPEEDS_FIG3):
        case = cases[speed]
        s, t = _samples(run_dir, case), _training(run_dir, case)
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True, layout="constrained")
        values = [s[f"full:{OUTPUT}"], s[f"{RSM}:{OUTPUT}"]]
        vmax = float(np.nanmax(values[0]))
        for ax, v, title in zip(axes, values, ("full MCS", "two-region RSM")):
            sc = ax.scatter(
                s["thickness"] * 1e3, s["youngs_modulus"] / 1e9, c=v, s=3, vmin=0, vmax=vmax
            )
            ax.plot(
                t["thickness"] * 1e3, t["youngs_modulus"] / 1e9, "k+", ms=9, label="training runs"
            )
            hh = np.linspace(s["thickness"].min(), s["thickness"].max(), 200)
            for method, style in ((RSM, "r-"), ("change-surface", "m--")):
                regimes = case["methods"].get(method, {}).get("regime_statistics") or {}
                b = regimes.get(OUTPUT, {}).get("boundary", {})
                if b.get("kind") == "change-line":  # x~ y~ = a^2
                    ee = b["a"] ** 2 / (hh / h_mean) * e_mean
                    ax.plot(
                        hh * 1e3,
                        ee / 1e9,
                        style,
                        lw=1.5,
                        label=r"change line $\tilde x \tilde y = a^2$",
                    )
                elif b.get("kind") == "power-law":  # x~^p1 y~^p2 = level
                    p1, p2 = b["exponents"]
                    ee = (b["level"] / (hh / h_mean) ** p1) ** (1.0 / p2) * e_mean
                    label = f"change surface (p = {p1:.2f}, {p2:.2f})"
                    ax.plot(hh * 1e3, ee / 1e9, style, lw=1.5, label=label)
            ax.set(title=f"{title}, U = {speed:g} m/s", xlabel="thickness (mm)")
            ax.set_ylim(s["youngs_modulus"].min() / 1e9, s["youngs_modulus"].max() / 1e9)
        axes[0].set_ylabel("Young's modulus (GPa)")
        axes[0].legend(fontsize="small", loc="upper right")
        fig.colorbar(sc, ax=axes.tolist(), label="rms tip deflection / h")
        path = out / f"fig{number:02d}_plane_{speed:g}.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths


def figures_pdf(
    run_dir: Path, results: dict, out: Path, first_number: int, methods: list[str]
) -> list[Path]:
    """Probability of the rms amplitude per speed, methods vs full MCS (Figs. 7-16)."""
    paths = []
    for k, (speed, case) in enumerate(sorted(_cases(results).items())):
        s = _samples(run_dir, case)
        full = s[f"full:{OUTPUT}"]
        edges = np.linspace(min(0.0, np.nanmin(full)), np.nanmax(full) * 1.1 + 1e-3, 41)
        fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
        for j, method in enumerate(["full", *methods]):
            v = s[f"{method}:{OUTPUT}"]
            v = v[np.isfinite(v)]
            p, _ = np.histogram(np.clip(v, edges[0], edges[-1]), bins=edges)
            ax.step(
                edges[:-1],
                p / len(v),
                where="post",
                lw=2.0 if method == "full" else 1.2,
                color="k" if method == "full" else f"C{j}",
                label=method,
            )
        det = case["deterministic"]["outputs"][OUTPUT]
        ax.axvline(det, color="r", ls="--", label=f"deterministic ({det:.3f})")
        ax.set(xlabel="rms tip deflection / h", ylabel="probability", title=f"U = {speed:g} m/s")
        ax.legend(fontsize="small")
        path = out / f"fig{first_number + k:02d}_probability_{speed:g}.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths


def figure_17(studies: dict[str, dict], out: Path, level: str, methods: list[str]) -> Path:
    """P(rms > level) vs speed, full MCS and surrogates, 1-D and 2-D (the paper's Fig. 17)."""
    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    for dim, (label, results) in enumerate(studies.items()):
        for j, method in enumerate(["full", *methods]):
            speeds, p, lo, hi = [], [], [], []
            for speed, case in sorted(_cases(results).items()):
                stats = case["methods"].get(method, {}).get("stats", {}).get(OUTPUT)
                if not stats:
                    continue
                speeds.append(speed)
                p.append(stats["exceedance"][level])
                lo.append(stats["exceedance_ci"][level][0])
                hi.append(stats["exceedance_ci"][level][1])
            p, lo, hi = map(np.asarray, (p, lo, hi))
            ax.errorbar(
                np.asarray(speeds) + 0.12 * (j - 1) + 0.04 * dim,
                p,
                yerr=[p - lo, hi - p],
                fmt=("o-" if method == "full" else "s--"),
                ms=4,
                capsize=2,
                color=("k" if method == "full" else f"C{j}"),
                alpha=1.0 if dim == 0 else 0.6,
                label=f"{method} ({label})",
            )
    ax.set(
        xlabel="flow speed U (m/s)",
        ylabel=f"P(rms > {level})",
        title=f"Probability that the rms tip response exceeds {level}",
    )
    ax.legend(fontsize="x-small", ncol=2)
    path = out / f"fig17_exceedance_{level}.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _seconds(results: dict, case: dict, method: str) -> float:
    """A method's compute seconds in a case (timings.json, beside results.json)."""
    return float(method_timings(results, case["index"], method).get("seconds", float("nan")))


def table(studies: dict[str, dict], levels: list[str]) -> str:
    """Markdown: per study, speed and method the statistics and costs."""
    lines = []
    for label, results in studies.items():
        lines += [f"### {label}", ""]
        head = "| U (m/s) | method | mean | std | " + " | ".join(
            f"P(>{lv}) [95% CI]" for lv in levels
        )
        lines += [
            head + " | KS to full | full-model runs | seconds |",
            "|" + "---|" * (7 + len(levels)),
        ]
        for speed, case in sorted(_cases(results).items()):
            for method, entry in case["methods"].items():
                st = entry.get("stats", {}).get(OUTPUT)
                if not st:
                    continue
                ps = " | ".join(
                    f"{st['exceedance'][lv]:.4f} [{st['exceedance_ci'][lv][0]:.3f}, {st['exceedance_ci'][lv][1]:.3f}]"
                    for lv in levels
                )
                ks = st.get("ks_distance")
                ks = f"{ks:.3f}" if isinstance(ks, (int, float)) else "-"
                lines.append(
                    f"| {speed:g} | {method} | {st['mean']:.4f} | {st['std']:.4f} | {ps} | {ks} | {entry['n_model_evaluations']} | {_seconds(results, case, method):.3g} |"
                )
        full_s = sum(_seconds(results, c, "full") for c in results["cases"])
        rsm_s = sum(_seconds(results, c, RSM) for c in results["cases"])
        full_n = sum(c["methods"]["full"]["n_model_evaluations"] for c in results["cases"])
        rsm_n = sum(c["methods"][RSM]["n_model_evaluations"] for c in results["cases"])
        n_mc = (results["study"].get("monte_carlo") or {}).get("size", "?")
        lines += [
            "",
            f"Cost, all {len(results['cases'])} speeds: full MCS {full_n} runs, {full_s:.1f} s; two-region RSM {rsm_n} runs, "
            f"{rsm_s:.2f} s (training runs + fit + {n_mc} predictions per speed); ratio **{full_s / rsm_s:.0f}** in time, "
            f"{full_n / rsm_n:.0f} in full-model runs.",
            "",
        ]
        worst = {}
        for case in results["cases"]:
            ref = case["methods"]["full"]["stats"][OUTPUT]["exceedance"]
            for method, entry in case["methods"].items():
                st = entry.get("stats", {}).get(OUTPUT)
                if method == "full" or not st:
                    continue
                err = max(abs(st["exceedance"][lv] - ref[lv]) for lv in levels)
                worst[method] = max(worst.get(method, 0.0), err)
        lines += [
            "Largest |P(rms > level) - P_full| over the five speeds and both levels: "
            + ", ".join(f"{m} {e:.4f}" for m, e in sorted(worst.items(), key=lambda kv: kv[1])),
            "",
        ]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_1d", type=Path, help="--out of examples/attar_dowell_1d.toml")
    parser.add_argument(
        "run_2d", type=Path, nargs="?", help="--out of examples/attar_dowell_2d.toml"
    )
    parser.add_argument("--out", type=Path, help="figure directory (default: RUN_1D/reproduction)")
    parser.add_argument("--table", type=Path, help="also write the table to this file")
    args = parser.parse_args()
    for run, study in ((args.run_1d, "1d"), (args.run_2d, "2d")):
        if run is not None and not (run / RESULTS_NAME).is_file():
            parser.exit(
                2,
                f"error: {run / RESULTS_NAME}: no such file (run `uq run "
                f"examples/attar_dowell_{study}.toml --out {run}` first)\n",
            )
    if args.out is None:
        args.out = args.run_1d / "reproduction"
    args.out.mkdir(parents=True, exist_ok=True)
    studies = {"1-D (thickness)": read_results(args.run_1d / "results.json")}
    r1 = studies["1-D (thickness)"]
    figure_1(args.run_1d, r1, args.out)
    figure_3(args.run_1d, r1, args.out)
    figures_pdf(args.run_1d, r1, args.out, 7, [RSM, "change-surface", "pce"])
    if args.run_2d:
        r2 = read_results(args.run_2d / "results.json")
        studies["2-D (thickness, modulus)"] = r2
        figures_4_6(args.run_2d, r2, args.out)
        figures_pdf(args.run_2d, r2, args.out, 12, [RSM, "change-surface", "pce"])
    levels = list(r1["cases"][0]["methods"]["full"]["stats"][OUTPUT]["exceedance"])
    for level in levels:
        figure_17(studies, args.out, level, [RSM, "change-surface", "pce"])
    text = table(studies, levels)
    if args.table:
        args.table.write_text(text + "\n")
    print(text)
    print(f"figures in {args.out}")


if __name__ == "__main__":
    main()
