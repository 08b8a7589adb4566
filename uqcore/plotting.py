"""Figures of a study, drawn from ``results.json`` (and the samples CSV next to it).

All figures are PNG files written with matplotlib's non-interactive Agg backend:

- ``response_case<i>_<output>.png``: the output against each random input: training
  points, each surrogate along that input (others at their mean), and the full-model
  reference sample when there is one (the paper's Fig. 3);
- ``pdf_case<i>_<output>.png``: probability density of each method's sample over shared
  bins, the deterministic (mean-parameter) response marked (Figs. 7-16);
- ``plane_case<i>_<output>.png`` (two random inputs only): the Monte Carlo points over
  the input plane coloured by each method's output, training points marked (Figs. 4-6);
- ``exceedance_<output>.png``: ``P(output > level)`` against the swept parameter for each
  method, with its confidence interval (Fig. 17).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uqcore.study.results import read_csv  # noqa: E402

_DPI = 120


def _case_title(case: Mapping[str, Any]) -> str:
    swept = case.get("swept") or {}
    return ", ".join(f"{k} = {v:g}" for k, v in swept.items()) or "single case"


def _surrogates(case: Mapping[str, Any]) -> list[str]:
    return [m for m in case["methods"] if m != "full"]


def plot_response(
    case: Mapping[str, Any], output: str, path: Path, samples: Mapping[str, np.ndarray] | None
) -> Path:
    """The output against each random input: training points, surrogates, reference."""
    training = case.get("training") or {}
    names = list((training.get("inputs") or {}).keys())
    if not names:
        for m in _surrogates(case):
            names = list(case["methods"][m].get("curves", {}).get(output, {}).keys())
            if names:
                break
    if not names and samples:
        names = [k for k in samples if ":" not in k]
    fig, axes = plt.subplots(1, max(len(names), 1), figsize=(5.0 * max(len(names), 1), 4.0))
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, names):
        if samples and f"full:{output}" in samples and name in samples:
            y = samples[f"full:{output}"]
            ok = np.isfinite(y)
            ax.plot(samples[name][ok], y[ok], ".", ms=2, color="0.6", label="full model (MC)")
        for m in _surrogates(case):
            curve = case["methods"][m].get("curves", {}).get(output, {}).get(name)
            if curve:
                ax.plot(curve["x"], [np.nan if v is None else v for v in curve["y"]], label=m)
        designs = [("training points", training, "ko")]
        markers = iter("sD^v<>p*h")
        for m in _surrogates(case):
            if case["methods"][m].get("training"):
                designs.append(
                    (f"{m} training", case["methods"][m]["training"], next(markers, "s"))
                )
        for label, tr, marker in designs:
            if not tr.get("inputs") or output not in tr.get("outputs", {}):
                continue
            x = np.asarray(tr["inputs"][name], dtype=float)
            y = np.array([np.nan if v is None else v for v in tr["outputs"][output]])
            ok = np.isfinite(y)
            ax.plot(x[ok], y[ok], marker, mfc="none", label=label)
            if (~ok).any():
                ax.plot(x[~ok], np.zeros((~ok).sum()), "rx", label=f"failed runs ({label})")
        ax.set_xlabel(name)
        ax.set_ylabel(output)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize="small")
    fig.suptitle(f"{output} vs random inputs ({_case_title(case)}); others at their mean")
    fig.tight_layout()
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path


def plot_plane(
    case: Mapping[str, Any], output: str, path: Path, samples: Mapping[str, np.ndarray]
) -> Path | None:
    """For two random inputs: the Monte Carlo points coloured by each method's output,
    training points marked (the paper's Figs. 4-6)."""
    names = [k for k in samples if ":" not in k]
    methods = [m for m in case["methods"] if f"{m}:{output}" in samples]
    if len(names) != 2 or not methods:
        return None
    values = [samples[f"{m}:{output}"] for m in methods]
    finite = np.concatenate([v[np.isfinite(v)] for v in values])
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    fig, axes = plt.subplots(
        1,
        len(methods),
        figsize=(3.8 * len(methods) + 1.0, 3.8),
        squeeze=False,
        sharey=True,
        layout="constrained",
    )
    training = case.get("training") or {}
    for ax, method, v in zip(axes[0], methods, values):
        ok = np.isfinite(v)
        sc = ax.scatter(
            samples[names[0]][ok], samples[names[1]][ok], c=v[ok], s=3, vmin=vmin, vmax=vmax
        )
        tr = case["methods"][method].get("training") or training
        if tr.get("inputs"):
            ax.plot(tr["inputs"][names[0]], tr["inputs"][names[1]], "k+", ms=8, label="training")
            ax.legend(fontsize="small", loc="upper right")
        ax.set_title(method)
        ax.set_xlabel(names[0])
    axes[0][0].set_ylabel(names[1])
    fig.colorbar(sc, ax=axes[0].tolist(), label=output)
    fig.suptitle(f"{output} over the random inputs ({_case_title(case)})")
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path


def plot_distributions(case: Mapping[str, Any], output: str, path: Path) -> Path:
    """Densities of every method over the shared bins, deterministic response marked."""
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    for method, entry in case["methods"].items():
        st = entry.get("stats", {}).get(output)
        if not st or "histogram" not in st:
            continue
        h = st["histogram"]
        edges = np.asarray(h["edges"], dtype=float)
        dens = np.asarray(h["density"], dtype=float)
        if method == "full":
            ax.bar(
                edges[:-1], dens, width=np.diff(edges), align="edge", color="0.8", label="full MC"
            )
        else:
            ks = st.get("ks_distance")
            label = method if ks is None else f"{method} (KS {ks:.3f})"
            ax.stairs(dens, edges, label=label, lw=1.5)
    det = (case.get("deterministic") or {}).get("outputs", {}).get(output)
    if det is not None:
        ax.axvline(det, color="k", ls="--", lw=1, label="deterministic (mean inputs)")
    ax.set_xlabel(output)
    ax.set_ylabel("probability density")
    ax.set_title(_case_title(case))
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path


def plot_exceedance(results: Mapping[str, Any], output: str, path: Path) -> Path | None:
    """``P(output > level)`` against the (first) swept parameter, one line per method."""
    cases = results["cases"]
    levels: list[str] = []
    for case in cases:
        for entry in case["methods"].values():
            for key in entry.get("stats", {}).get(output, {}).get("exceedance", {}):
                if key not in levels:
                    levels.append(key)
    if not levels:
        return None
    swept = list((cases[0].get("swept") or {}).keys())
    if swept:
        xname = swept[0]
        xs = np.array([c["swept"][xname] for c in cases], dtype=float)
    else:
        xname, xs = "case", np.arange(len(cases), dtype=float)
    methods: list[str] = []
    for case in cases:
        methods += [m for m in case["methods"] if m not in methods]
    fig, axes = plt.subplots(1, len(levels), figsize=(5.5 * len(levels), 4.0), squeeze=False)
    span = float(np.ptp(xs)) if len(xs) > 1 else 1.0
    for ax, level in zip(axes[0], levels):
        for k, method in enumerate(methods):
            dodge = (k - (len(methods) - 1) / 2) * 0.008 * span  # keep error bars apart
            p, lo, hi = [], [], []
            for case in cases:
                st = case["methods"].get(method, {}).get("stats", {}).get(output, {})
                val = st.get("exceedance", {}).get(level)
                own = (st.get("surrogate_ci") or {}).get("exceedance", {}).get(level)
                ci = own or st.get("exceedance_ci", {}).get(level) or [np.nan, np.nan]
                p.append(np.nan if val is None else val)
                lo.append(np.nan if ci[0] is None else ci[0])
                hi.append(np.nan if ci[1] is None else ci[1])
            p, lo, hi = (np.asarray(v, dtype=float) for v in (p, lo, hi))
            style = dict(color="k", marker="s") if method == "full" else dict(marker="o")
            ax.errorbar(xs + dodge, p, yerr=[p - lo, hi - p], capsize=3, label=method, **style)
        ax.set_xlabel(xname)
        ax.set_ylabel(f"P({output} > {level})")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small")
    ci = results.get("exceedance_ci_method", "")
    fig.suptitle(f"exceedance probability (surrogates: their own error; full model: {ci})")
    fig.tight_layout()
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path


def render_figures(results: Mapping[str, Any], out_dir: str | Path) -> list[Path]:
    """Draw every figure of a study into ``out_dir``; returns the files written."""
    out = Path(out_dir)
    written: list[Path] = []
    outputs = results.get("outputs") or []
    for case in results["cases"]:
        i = case["index"]
        samples = None
        sfile = case.get("samples_file")
        if sfile and (out / sfile).exists():
            samples = read_csv(out / sfile)
        for o in case.get("outputs", outputs):
            written.append(plot_response(case, o, out / f"response_case{i}_{o}.png", samples))
            written.append(plot_distributions(case, o, out / f"pdf_case{i}_{o}.png"))
            if samples is not None:
                plane = plot_plane(case, o, out / f"plane_case{i}_{o}.png", samples)
                if plane is not None:
                    written.append(plane)
    for o in outputs:
        p = plot_exceedance(results, o, out / f"exceedance_{o}.png")
        if p is not None:
            written.append(p)
    return written
