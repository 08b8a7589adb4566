"""Figures of a study, drawn from ``results.json`` (and the samples CSV next to it).

All figures are PNG files written with matplotlib's non-interactive Agg backend. A case's
figures are named after its swept values (:func:`uqcore.study.naming.case_label`), e.g.
``pdf_rms_tip_velocity=23.png``; a study with nothing swept has one case and no label:

- ``response_<output>_<case>.png``: the output against each random input: training
  points, each surrogate along that input (others at their mean), and the full-model
  reference sample when there is one (the paper's Fig. 3);
- ``pdf_<output>_<case>.png``: probability density of each method's sample over shared
  bins, the deterministic (mean-parameter) response marked (Figs. 7-16);
- ``plane_<output>_<case>.png`` (two random inputs only): the Monte Carlo points over
  the input plane coloured by each method's output, training points marked (Figs. 4-6);
- ``exceedance_<output>.png``: ``P(output > level)`` for each method with its confidence
  interval, against the swept parameter (Fig. 17), or method by method when nothing is
  swept.

Every axis carries its unit (from ``results["units"]``, or from the model's own input and
output specs for older results). Each method keeps one colour, line style and marker in
every figure, and methods are drawn in the study's order, so two methods whose curves
coincide are both visible. File names are built only from checked components, and a
samples file named in ``results.json`` is read only from inside the run directory.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uqcore.study.naming import case_label, file_stem, path_under  # noqa: E402
from uqcore.study.results import read_csv  # noqa: E402

_DPI = 120
_TITLE_WIDTH = 70  # characters per title line before wrapping

_COLOURS = [plt.get_cmap("tab10")(k) for k in range(10)]
_LINES = ["-", "--", "-.", ":", (0, (5, 1, 1, 1)), (0, (3, 1, 1, 1, 1, 1))]
_MARKERS = ["o", "s", "^", "D", "v", "P", "X", "<", ">", "h"]
FULL_STYLE = {"color": "0.25", "ls": "-", "marker": "s"}


# -- labels --------------------------------------------------------------------------------
def model_units(results: Mapping[str, Any]) -> dict[str, str]:
    """Unit of every input and output of the study's model, by name.

    ``results["units"]`` when the run recorded it; otherwise the model is built from the
    registry with the study's options and its specs are read (an unknown or unbuildable
    model gives no units rather than no figures).
    """
    units = results.get("units")
    if isinstance(units, Mapping):
        return {str(k): str(v) for k, v in units.items()}
    model = (results.get("study") or {}).get("model") or {}
    name = model.get("name") or (results.get("model") or {}).get("name")
    if not isinstance(name, str):
        return {}
    try:
        import uqcore

        m: Any = uqcore.load_model(name, **dict(model.get("options") or {}))
    except Exception:  # figures of a run whose model is no longer installed
        return {}
    return {s.name: s.unit for s in (*m.inputs, *m.outputs)}


def axis_label(name: str, units: Mapping[str, str]) -> str:
    """``name [unit]``; ``name [-]`` for a dimensionless quantity (unit ``"1"``)."""
    unit = units.get(name)
    if unit is None or unit == "":
        return name
    return f"{name} [{'-' if unit == '1' else unit}]"


def value_with_unit(value: float, name: str, units: Mapping[str, str]) -> str:
    unit = units.get(name, "")
    return f"{value:g}" if unit in ("", "1") else f"{value:g} {unit}"


def case_title(case: Mapping[str, Any], units: Mapping[str, str] | None = None) -> str:
    """``velocity = 23 m/s``, or ``single case`` when nothing is swept."""
    swept = case.get("swept") or {}
    units = units or {}
    return (
        ", ".join(f"{k} = {value_with_unit(v, k, units)}" for k, v in swept.items())
        or "single case"
    )


def _at(case: Mapping[str, Any], units: Mapping[str, str], sep: str = ": ") -> str:
    """``sep`` and the case's swept values, or nothing when nothing is swept."""
    return sep + case_title(case, units) if case.get("swept") else ""


def _title(*parts: str) -> str:
    return "\n".join(textwrap.fill(p, _TITLE_WIDTH) for p in parts if p)


# -- styles --------------------------------------------------------------------------------
def method_order(results: Mapping[str, Any]) -> list[str]:
    """Every method of the study in the study's order, the full model last."""
    methods: list[str] = []
    for case in results["cases"]:
        methods += [m for m in case["methods"] if m not in methods]
    return [m for m in methods if m != "full"] + (["full"] if "full" in methods else [])


def method_styles(methods: Sequence[str]) -> dict[str, dict[str, Any]]:
    """One colour, line style and marker per method, fixed by its place in the study."""
    styles: dict[str, dict[str, Any]] = {}
    k = 0
    for m in methods:
        if m == "full":
            styles[m] = dict(FULL_STYLE)
            continue
        styles[m] = {
            "color": _COLOURS[k % len(_COLOURS)],
            "ls": _LINES[k % len(_LINES)],
            "marker": _MARKERS[k % len(_MARKERS)],
        }
        k += 1
    return styles


def _outside_legend(fig: Any, ax: Any) -> None:
    """The legend to the right of the axes, never over the data."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside right center", fontsize="small")


def _nan(values: Sequence[Any]) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def _surrogates(case: Mapping[str, Any], order: Sequence[str]) -> list[str]:
    return [m for m in order if m in case["methods"] and m != "full"]


# -- figures -------------------------------------------------------------------------------
def plot_response(
    case: Mapping[str, Any],
    output: str,
    path: Path,
    samples: Mapping[str, np.ndarray] | None,
    units: Mapping[str, str] | None = None,
    styles: Mapping[str, Mapping[str, Any]] | None = None,
) -> Path:
    """The output against each random input: training points, surrogates, reference."""
    units = units or {}
    order = list(styles) if styles else [m for m in case["methods"]]
    styles = styles or method_styles(order)
    training = case.get("training") or {}
    surrogates = _surrogates(case, order)
    names = list((training.get("inputs") or {}).keys())
    if not names:
        for m in surrogates:
            names = list(case["methods"][m].get("curves", {}).get(output, {}).keys())
            if names:
                break
    if not names and samples:
        names = [k for k in samples if ":" not in k]
    ncol = max(len(names), 1)
    fig, axes = plt.subplots(
        1, ncol, figsize=(4.6 * ncol + 2.6, 4.2), squeeze=False, layout="constrained"
    )
    for ax, name in zip(axes[0], names):
        if samples and f"full:{output}" in samples and name in samples:
            y = samples[f"full:{output}"]
            ok = np.isfinite(y)
            if ok.any():
                ax.plot(
                    samples[name][ok],
                    y[ok],
                    ".",
                    ms=2,
                    color="0.65",
                    label="full model (MC)",
                    zorder=1,
                )
        for k, m in enumerate(surrogates):
            curve = case["methods"][m].get("curves", {}).get(output, {}).get(name)
            if not curve:
                continue
            x, y = np.asarray(curve["x"], dtype=float), _nan(curve["y"])
            step = max(len(x) // 8, 1)
            st = styles[m]
            ax.plot(
                x,
                y,
                color=st["color"],
                ls=st["ls"],
                marker=st["marker"],
                markevery=(k * step // max(len(surrogates), 1), step),
                ms=5,
                mfc="none",
                lw=1.6,
                label=m,
                zorder=2 + k,
            )
        designs = [("training points", training, {"color": "k", "marker": "o"})]
        for m in surrogates:
            if case["methods"][m].get("training"):
                st = styles[m]
                designs.append(
                    (f"{m} training", case["methods"][m]["training"], {**st, "marker": "*"})
                )
        for label, tr, st in designs:
            if not tr.get("inputs") or output not in tr.get("outputs", {}):
                continue
            x = np.asarray(tr["inputs"][name], dtype=float)
            y = _nan(tr["outputs"][output])
            ok = np.isfinite(y)
            ax.plot(
                x[ok],
                y[ok],
                ls="none",
                marker=st["marker"],
                color=st["color"],
                mfc="none",
                ms=8,
                mew=1.3,
                label=label if ok.any() else "_nolegend_",
                zorder=20,
            )
            if (~ok).any():  # no output to plot: marked along the bottom of the axes
                ax.plot(
                    x[~ok],
                    np.full((~ok).sum(), 0.03),
                    "rx",
                    ms=8,
                    transform=ax.get_xaxis_transform(),
                    label=f"failed runs ({label}), at the bottom",
                    zorder=21,
                )
        ax.set_xlabel(axis_label(name, units))
        ax.set_ylabel(axis_label(output, units))
        ax.grid(alpha=0.3)
    _outside_legend(fig, axes[0][0])
    fig.suptitle(
        _title(
            f"{output} along each random input",
            (case_title(case, units) + "; " if case.get("swept") else "")
            + "other inputs at their mean",
        )
    )
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path


def plot_plane(
    case: Mapping[str, Any],
    output: str,
    path: Path,
    samples: Mapping[str, np.ndarray],
    units: Mapping[str, str] | None = None,
    order: Sequence[str] | None = None,
) -> Path | None:
    """For two random inputs: the Monte Carlo points coloured by each method's output,
    training points marked (the paper's Figs. 4-6)."""
    units = units or {}
    names = [k for k in samples if ":" not in k]
    methods = [m for m in (order or case["methods"]) if f"{m}:{output}" in samples]
    if len(names) != 2 or not methods:
        return None
    values = [samples[f"{m}:{output}"] for m in methods]
    # one colour scale: the reference's range when there is one, so a surrogate's
    # excursions (clipped, the colour bar extended) do not wash out the others
    ref = samples.get(f"full:{output}")
    basis = ref[np.isfinite(ref)] if ref is not None else np.array([])
    if basis.size == 0:
        basis = np.concatenate([v[np.isfinite(v)] for v in values])
    vmin, vmax = (float(basis.min()), float(basis.max())) if basis.size else (0.0, 1.0)
    ncol = 2 if len(methods) == 4 else min(len(methods), 3)
    nrow = -(-len(methods) // ncol)
    fig, axes = plt.subplots(
        nrow,
        ncol,
        figsize=(3.6 * ncol + 1.4, 3.3 * nrow + 0.8),
        squeeze=False,
        sharex=True,
        sharey=True,
        layout="constrained",
    )
    training = case.get("training") or {}
    sc = None
    for ax, method, v in zip(axes.flat, methods, values):
        ok = np.isfinite(v)
        sc = ax.scatter(
            samples[names[0]][ok], samples[names[1]][ok], c=v[ok], s=3, vmin=vmin, vmax=vmax
        )
        tr = case["methods"][method].get("training") or training
        if method != "full" and tr.get("inputs"):
            ax.plot(
                tr["inputs"][names[0]],
                tr["inputs"][names[1]],
                "r+",
                ms=9,
                mew=1.8,
                label="training",
            )
        ax.set_title(method, fontsize="medium")
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(methods) :]:
        ax.set_visible(False)
    for col in range(ncol):  # the lowest drawn panel of each column carries the x axis
        ax = axes[(len(methods) - 1 - col) // ncol, col]
        ax.xaxis.set_tick_params(labelbottom=True)
        ax.set_xlabel(axis_label(names[0], units))
    for ax in axes[:, 0]:
        ax.set_ylabel(axis_label(names[1], units))
    if sc is not None:
        fig.colorbar(sc, ax=axes, label=axis_label(output, units), shrink=0.9, extend="both")
    fig.suptitle(_title(f"{output} over the random inputs{_at(case, units)} (+: training points)"))
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path


def plot_distributions(
    case: Mapping[str, Any],
    output: str,
    path: Path,
    units: Mapping[str, str] | None = None,
    styles: Mapping[str, Mapping[str, Any]] | None = None,
) -> Path:
    """Densities of every method over the shared bins, deterministic response marked."""
    units = units or {}
    order = list(styles) if styles else [m for m in case["methods"]]
    styles = styles or method_styles(order)
    fig, ax = plt.subplots(figsize=(8.2, 4.2), layout="constrained")
    methods = [m for m in order if m in case["methods"]]
    if "full" in methods:  # the reference first, underneath everything
        methods = ["full"] + [m for m in methods if m != "full"]
    surrogates = [m for m in methods if m != "full"]
    for method in methods:
        st = case["methods"][method].get("stats", {}).get(output)
        if not st or "histogram" not in st:
            continue
        h = st["histogram"]
        edges = np.asarray(h["edges"], dtype=float)
        dens = _nan(h["density"])
        if method == "full":
            ax.bar(
                edges[:-1],
                dens,
                width=np.diff(edges),
                align="edge",
                color="0.85",
                edgecolor="0.7",
                lw=0.5,
                label="full model (MC)",
                zorder=1,
            )
            continue
        ks = st.get("ks_distance")
        label = method if ks is None else f"{method} (KS {ks:.3f})"
        k = surrogates.index(method)
        s = styles[method]
        ax.stairs(dens, edges, color=s["color"], ls=s["ls"], lw=1.8, zorder=2 + k)
        centres = 0.5 * (edges[:-1] + edges[1:])
        step = max(len(centres) // 6, 1)
        ax.plot(
            centres,
            dens,
            ls="none",
            marker=s["marker"],
            color=s["color"],
            mfc="none",
            ms=5,
            markevery=(k * step // max(len(surrogates), 1), step),
            zorder=2 + k,
        )
        ax.plot([], [], color=s["color"], ls=s["ls"], marker=s["marker"], mfc="none", label=label)
    det = (case.get("deterministic") or {}).get("outputs", {}).get(output)
    if det is not None:
        ax.axvline(det, color="k", ls="--", lw=1, label="deterministic (mean inputs)", zorder=30)
    ax.set_xlabel(axis_label(output, units))
    unit = units.get(output, "")
    ax.set_ylabel("probability density" + (f" [1/{unit}]" if unit not in ("", "1") else ""))
    ax.set_title(_title(f"distribution of {output}{_at(case, units)}"))
    ax.grid(alpha=0.3)
    _outside_legend(fig, ax)
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path


def _exceedance_levels(cases: Sequence[Mapping[str, Any]], output: str) -> list[str]:
    levels: list[str] = []
    for case in cases:
        for entry in case["methods"].values():
            for key in entry.get("stats", {}).get(output, {}).get("exceedance", {}):
                if key not in levels:
                    levels.append(key)
    return levels


def _exceedance(case: Mapping[str, Any], method: str, output: str, level: str):
    st = case["methods"].get(method, {}).get("stats", {}).get(output, {})
    val = st.get("exceedance", {}).get(level)
    own = (st.get("surrogate_ci") or {}).get("exceedance", {}).get(level)  # the surrogate's error
    ci = own or st.get("exceedance_ci", {}).get(level) or [None, None]
    return tuple(np.nan if v is None else float(v) for v in (val, ci[0], ci[1]))


def _bars_note(results: Mapping[str, Any], output: str) -> list[str]:
    """What the error bars of the exceedance figure are: each surrogate's own interval
    (``surrogate_ci``) where it has one, else its sample's; the full model's sample's."""
    ci = str(results.get("exceedance_ci_method") or "")
    ci = (ci[:1].upper() + ci[1:]) if ci else "binomial"
    own: set[float] = set()
    sampled = False
    for case in results["cases"]:
        for method, entry in case["methods"].items():
            st = (entry.get("stats") or {}).get(output) or {}
            if method == "full" or not st:
                continue
            sci = st.get("surrogate_ci") or {}
            if sci.get("exceedance"):
                own.add(float(sci.get("confidence") or 0.0))
            else:
                sampled = True
    lines = []
    if own:
        conf = "/".join(f"{c:.0%}" for c in sorted(own) if c) or "own"
        lines.append(f"bars: each surrogate's own {conf} error interval (fit and Monte Carlo)")
    if sampled:
        lines.append(
            f"{'other ' if own else ''}surrogates: {ci} interval of their Monte Carlo sample"
        )
    lines.append(f"full model: {ci} confidence interval of its Monte Carlo sample")
    return lines


def plot_exceedance(
    results: Mapping[str, Any],
    output: str,
    path: Path,
    units: Mapping[str, str] | None = None,
) -> Path | None:
    """``P(output > level)`` with confidence intervals, one panel per level.

    Against the swept parameter when exactly one is swept, against the cases when several
    are, and method by method (side by side, with their intervals) when nothing is swept.
    """
    units = units if units is not None else model_units(results)
    cases = results["cases"]
    levels = _exceedance_levels(cases, output)
    if not levels:
        return None
    order = method_order(results)
    styles = method_styles(order)
    swept = list((cases[0].get("swept") or {}).keys())
    ncol = len(levels)
    single = len(cases) == 1
    width = (max(0.55 * len(order), 3.2) if single else 4.8) * ncol + 2.6
    fig, axes = plt.subplots(1, ncol, figsize=(width, 4.2), squeeze=False, layout="constrained")
    if len(swept) == 1 and not single:
        xs = np.array([c["swept"][swept[0]] for c in cases], dtype=float)
        xlabel = axis_label(swept[0], units)
        ticks = None
    else:
        xs = np.arange(len(cases), dtype=float)
        xlabel = "case" if not single else ""
        ticks = [case_label(c.get("swept") or {}) or "single case" for c in cases]
    span = float(np.ptp(xs)) if len(xs) > 1 else 1.0
    level_text = {lv: value_with_unit(float(lv), output, units) for lv in levels}
    for ax, level in zip(axes[0], levels):
        if single:  # methods side by side, each with its interval
            case = cases[0]
            present = [m for m in order if m in case["methods"]]
            for k, method in enumerate(present):
                p, lo, hi = _exceedance(case, method, output, level)
                st = styles[method]
                ax.errorbar(
                    [k],
                    [p],
                    yerr=[[p - lo], [hi - p]],
                    color=st["color"],
                    marker=st["marker"],
                    ms=7,
                    capsize=4,
                    ls="none",
                    label=method,
                )
            ax.set_xticks(range(len(present)), present, rotation=30, ha="right")
            ax.set_xlim(-0.6, len(present) - 0.4)
        else:
            for k, method in enumerate(order):
                dodge = (k - (len(order) - 1) / 2) * 0.012 * span  # keep error bars apart
                rows = np.array([_exceedance(c, method, output, level) for c in cases])
                p, lo, hi = rows[:, 0], rows[:, 1], rows[:, 2]
                st = styles[method]
                ax.errorbar(
                    xs + dodge,
                    p,
                    yerr=[p - lo, hi - p],
                    color=st["color"],
                    ls=st["ls"],
                    marker=st["marker"],
                    mfc="none",
                    ms=6,
                    capsize=3,
                    label=method,
                    zorder=2 + k,
                )
            if ticks is not None:
                ax.set_xticks(xs, ticks, rotation=30, ha="right")
            ax.set_xlabel(xlabel)
        ax.set_ylabel(f"P({output} > {level_text[level]})")
        ax.set_title(f"level {level_text[level]}", fontsize="medium")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
    _outside_legend(fig, axes[0][0])
    what = f"P({output} > level)"
    where = _at(cases[0], units, sep=", ") if single else ""
    fig.suptitle(_title(f"exceedance probability {what}{where}", *_bars_note(results, output)))
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path


# -- all figures of a run ------------------------------------------------------------------
def figure_name(kind: str, output: str, case: Mapping[str, Any] | None = None) -> str:
    """The checked file name of a figure, e.g. ``pdf_rms_tip_velocity=23.png``."""
    label = case_label(case.get("swept") or {}) if case is not None else ""
    return file_stem(kind, output, label) + ".png"


def read_case_samples(case: Mapping[str, Any], out_dir: Path) -> dict[str, np.ndarray] | None:
    """The case's Monte Carlo samples, read only from a plain file inside ``out_dir``."""
    sfile = case.get("samples_file")
    if not sfile:
        return None
    path = path_under(out_dir, str(sfile))
    return read_csv(path) if path.is_file() else None


def render_figures(results: Mapping[str, Any], out_dir: str | Path) -> list[Path]:
    """Draw every figure of a study into ``out_dir``; returns the files written.

    Every file name is checked (:func:`figure_name`) before anything is drawn, so a
    crafted ``results.json`` fails in one line instead of writing outside ``out_dir``.
    """
    # Text from results.json is drawn as it is: no mathtext, no LaTeX (which would run a
    # program), whatever the user's matplotlibrc says.
    with matplotlib.rc_context({"text.usetex": False, "text.parse_math": False}):
        return _render_figures(results, Path(out_dir))


def _render_figures(results: Mapping[str, Any], out: Path) -> list[Path]:
    outputs = results.get("outputs") or []
    units = model_units(results)
    order = method_order(results)
    styles = method_styles(order)
    plan = []
    for case in results["cases"]:
        for o in case.get("outputs", outputs):
            plan.append(
                (
                    case,
                    o,
                    {
                        k: path_under(out, figure_name(k, o, case))
                        for k in ("response", "pdf", "plane")
                    },
                )
            )
    tails = {o: path_under(out, figure_name("exceedance", o)) for o in outputs}
    written: list[Path] = []
    samples_of: dict[int, Any] = {}
    for case, o, paths in plan:
        key = id(case)
        if key not in samples_of:
            samples_of[key] = read_case_samples(case, out)
        samples = samples_of[key]
        written.append(plot_response(case, o, paths["response"], samples, units, styles))
        written.append(plot_distributions(case, o, paths["pdf"], units, styles))
        if samples is not None:
            plane = plot_plane(case, o, paths["plane"], samples, units, order)
            if plane is not None:
                written.append(plane)
    for o, path in tails.items():
        p = plot_exceedance(results, o, path, units)
        if p is not None:
            written.append(p)
    return written
