"""The converged-physics delta wing: convergence tables and the root-chord calibration.

Tables of docs/validation-coupled.md, "The converged configuration". Run from the
repository root::

    python examples/validation/converged_config.py check    # sparse solver vs dense (exact)
    python examples/validation/converged_config.py timing   # the same, time per solve
    python examples/validation/converged_config.py timing_diag # diagnostics(), both
    python examples/validation/converged_config.py crossover # dense vs sparse vs states
    python examples/validation/converged_config.py path     # dt and lattice at c = 0.34 m
    python examples/validation/converged_config.py flutter  # U_f, f_f vs each parameter
    python examples/validation/converged_config.py calib    # root_chord for the onset
    python examples/validation/converged_config.py rms      # saturated rms_tip vs the same
    python examples/validation/converged_config.py rms_next # dt 0.125 and 6 modes, refined
    python examples/validation/converged_config.py scheme   # the step, two time_schemes
    python examples/validation/converged_config.py scheme_cost # march cost, both schemes
    python examples/validation/converged_config.py lattice  # chordwise series, both schemes

The options are those of ``examples/attar_dowell_converged_1d.toml`` (``[model].options``).
Each table refines one parameter with the others at the chosen level. The linear flutter
speed is that of :func:`uq_deltawing.flutter.flutter_point` (the same one-step matrix,
:func:`~uq_deltawing.flutter.transition_matrix`, and the same growth rate: the largest real
part of the oscillatory eigenvalues), on a 5-speed linear scan, with the library's
shift-invert solve (``method = "shift-invert"``: the eigenvalues nearest the structural
frequencies on the unit circle) instead of a dense one: the matrix is sparse except its
2n structural and shed rows, and its size (2400 to 4800 wake and bound states here) makes
``numpy.linalg.eigvals`` take minutes per speed. ``check`` compares the two.
"""

from __future__ import annotations

import sys
import time
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
from scipy import optimize
from uq_deltawing import flutter
from uq_deltawing.geometry import THICKNESS
from uq_deltawing.model import DeltaWingModel

STUDY = Path(__file__).resolve().parents[1] / "attar_dowell_converged_1d.toml"
#: The onset the root chord is calibrated to (m/s): the paper-fidelity default's 25.72.
TARGET_ONSET = 25.72
#: Speeds of the rms table (m/s): 1.3 and 5.3 m/s above the calibrated onset.
RMS_SPEEDS = [27.0, 31.0]
#: Bending-mode counts of the ``modes`` section.
MODES = [3, 6, 10, 15]


def converged_options() -> dict[str, Any]:
    """``[model].options`` of the converged 1-D study file."""
    with STUDY.open("rb") as f:
        return dict(tomllib.load(f)["model"]["options"])


def growth_rate(lc: flutter.LinearCoupling, velocity: float) -> tuple[float, float]:
    """Largest real part (1/s) of the oscillatory eigenvalues and its frequency (Hz), by
    the library's shift-invert solve (:func:`uq_deltawing.flutter.critical_eigenvalue`)."""
    lam = flutter.critical_eigenvalue(lc, 1.0, THICKNESS, velocity, method="shift-invert")
    return lam.real, lam.imag / (2 * np.pi)


def flutter_point(model: DeltaWingModel, lo: float = 15.0, hi: float = 45.0) -> tuple[float, float]:
    """Linear flutter speed (m/s) and frequency (Hz) at the mean plate: first loss of
    stability on a 5-speed scan of [lo, hi], then Brent to 1e-3 m/s."""
    lc = model.linear
    grid = np.linspace(lo, hi, 5)
    prev = growth_rate(lc, grid[0])[0]
    for a, b in zip(grid[:-1], grid[1:], strict=True):
        r = growth_rate(lc, b)[0]
        if r > 0 >= prev:
            uf = optimize.brentq(lambda u: growth_rate(lc, u)[0], a, b, xtol=1e-3)
            return float(uf), growth_rate(lc, uf)[1]
        prev = r
    return float("nan"), float("nan")


def refinements(base: dict[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    """Per parameter: the change that refines it one level from the chosen options."""
    nc, dtf = base["n_chordwise"], base["dt_factor"]
    finer = 28 if nc == 20 else round(nc * 4 / 3)  # the next chordwise level
    return [
        ("dt_factor (step halved)", {"dt_factor": dtf / 2}),
        # the step is dt_factor root panel chords: scale it to keep the physical step
        (
            "n_chordwise (same step)",
            {"n_chordwise": finer, "dt_factor": round(dtf * finer / nc, 6)},
        ),
        (
            "n_spanwise",
            {"n_spanwise": 14 if base["n_spanwise"] == 10 else round(base["n_spanwise"] * 1.4)},
        ),
        ("wake_chords", {"wake_chords": 5.0}),
        ("n_out_of_plane", {"n_out_of_plane": 15}),
        ("mesh", {"mesh": 24}),
    ]


def label(change: dict[str, Any]) -> str:
    """``key=value, ...`` of an options change ("chosen" when empty)."""
    return ", ".join(f"{k}={v}" for k, v in change.items()) or "chosen"


def section_check() -> None:
    print("## check: shift-invert growth rate and U_f vs the dense solve (numpy eigvals)")
    for opts in ({}, {"dt_factor": 0.5}):
        lc = DeltaWingModel(**opts).linear
        for u in (20.0, 24.0, 28.0, 31.0):
            fast = growth_rate(lc, u)[0]
            dense = flutter.growth_rate(lc, 1.0, THICKNESS, u, method="dense")
            print(
                f"{label(opts) if opts else 'defaults':>16} U={u:4.1f}: sparse {fast:+.10f} dense {dense:+.10f} 1/s"
            )
        m = DeltaWingModel(**opts)
        kw: dict[str, Any] = {"u_min": 10.0, "u_max": 60.0, "n_scan": 12}
        p = flutter.flutter_point(m.linear, 1.0, THICKNESS, method="dense", **kw)
        q = flutter.flutter_point(m.linear, 1.0, THICKNESS, method="shift-invert", **kw)
        print(
            f"{label(opts) if opts else 'defaults':>16} U_f: sparse {flutter_point(m)[0]:.3f}, "
            f"library sparse {q.speed:.6f}, dense {p.speed:.6f} m/s"
        )


def section_timing() -> None:
    """One growth rate and one flutter point on the converged options, dense vs sparse."""
    m = DeltaWingModel(**converged_options())
    lc = m.linear
    print(f"## timing: converged options, {lc.n_states} states, one process")
    for method in ("shift-invert", "dense"):
        t0 = time.perf_counter()
        r = flutter.growth_rate(lc, 1.0, THICKNESS, 27.0, method=method)
        print(f"growth rate at 27 m/s, {method}: {r:+.10f} 1/s, {time.perf_counter() - t0:.2f} s")
    for method in ("shift-invert", "dense"):
        t0 = time.perf_counter()
        p = flutter.flutter_point(lc, 1.0, THICKNESS, 20.0, 40.0, n_scan=5, method=method)
        print(
            f"flutter point (scan 20-40 m/s, 5 speeds, Brent 1e-4), {method}: "
            f"U_f {p.speed:.6f} m/s, f_f {p.frequency_hz:.6f} Hz, {time.perf_counter() - t0:.1f} s",
            flush=True,
        )


def section_timing_diag() -> None:
    """``model.diagnostics()`` on the converged options: auto (shift-invert) vs dense."""
    m = DeltaWingModel(**converged_options())
    m.linear  # noqa: B018 - build it outside the timing
    print(f"## timing_diag: model.diagnostics(), {m.linear.n_states} states, one process")
    auto_limit = flutter.DENSE_MAX_STATES
    try:
        for limit in (auto_limit, 10**9):  # the second: dense at any size
            flutter.DENSE_MAX_STATES = limit
            t0 = time.perf_counter()
            d = m.diagnostics()
            print(
                f"diagnostics, DENSE_MAX_STATES={limit}: U_f {d['linear_flutter_speed']:.6f} m/s, "
                f"f_f {d['flutter_frequency_hz']:.6f} Hz, {time.perf_counter() - t0:.1f} s",
                flush=True,
            )
    finally:
        flutter.DENSE_MAX_STATES = auto_limit


def section_crossover() -> None:
    """Time per growth rate, dense vs shift-invert, as the states grow (``auto``'s limit)."""
    print("## crossover: seconds per growth rate at 27 m/s (best of 3), one process")
    print("| options | states | dense (s) | shift-invert (s) | dense / shift-invert |")
    print("|---|---|---|---|---|")
    cases: list[dict[str, Any]] = []
    for dtf in (1.0, 0.5, 0.375, 0.25):
        cases += [{"dt_factor": dtf}, {"dt_factor": dtf, "n_out_of_plane": 10}]
    for opts in cases:
        lc = DeltaWingModel(**opts).linear
        flutter.growth_rate(lc, 1.0, THICKNESS, 27.0, method="shift-invert")  # warm-up
        t = {}
        for method in ("dense", "shift-invert"):
            best = np.inf
            for _ in range(3):
                t0 = time.perf_counter()
                flutter.growth_rate(lc, 1.0, THICKNESS, 27.0, method=method)
                best = min(best, time.perf_counter() - t0)
            t[method] = best
        print(
            f"| {label(opts)} | {lc.n_states} | {t['dense']:.3f} | "
            f"{t['shift-invert']:.3f} | {t['dense'] / t['shift-invert']:.2f} |",
            flush=True,
        )


#: The ``lattice`` section's wing: the earlier 20 x 10 set (3-chord wake, 10 modes) at
#: the root chord of its mid-step-wake calibration, before the lattice was refined.
LATTICE_BASE = {"root_chord": 0.3724, "n_spanwise": 10}
#: Chordwise panel counts of the ``lattice`` section (each at U dt = 1/80 root chord).
CHORDWISE = [20, 28, 40, 60, 80]


def section_flutter(base: dict[str, Any] | None = None) -> None:
    base = base or converged_options()
    print("## flutter: linear U_f, f_f at the mean plate; one parameter refined at a time")
    print("chosen:", base)
    print("| refined | change | states | U_f (m/s) | f_f (Hz) | vs chosen |")
    print("|---|---|---|---|---|---|")
    ref = 0.0
    for name, change in [("-", {})] + refinements(base):
        t0 = time.perf_counter()
        m = DeltaWingModel(**{**base, **change})
        uf, ff = flutter_point(m, 20.0, 40.0)
        ref = ref or uf
        print(
            f"| {name} | {label(change)} | {m.linear.A.shape[0]} | {uf:.3f} | {ff:.3f} | "
            f"{100 * (uf / ref - 1):+.2f}% |  <!-- {time.perf_counter() - t0:.0f} s -->",
            flush=True,
        )


def section_path() -> None:
    base = {"root_chord": 0.34, "inplane": "full"}
    print("## path: how the levels were found (root_chord 0.34 m, 3 modes, 3-chord wake)")
    print("| lattice | dt_factor | step (root chords) | U_f (m/s) | f_f (Hz) |")
    print("|---|---|---|---|---|")
    cases = [(10, 10, d) for d in (1.0, 0.5, 0.25, 0.125, 0.0625)]
    cases += [(14, 14, 0.175), (20, 10, 0.25), (20, 20, 0.25), (28, 10, 0.35)]
    for nc, ns, dtf in cases:
        m = DeltaWingModel(**base, n_chordwise=nc, n_spanwise=ns, dt_factor=dtf)
        uf, ff = flutter_point(m, 20.0, 40.0)
        print(f"| {nc} x {ns} | {dtf:g} | 1/{nc / dtf:g} | {uf:.3f} | {ff:.3f} |", flush=True)


def section_calib() -> None:
    base = converged_options()
    print(f"## calib: root_chord with U_f = {TARGET_ONSET} m/s at the mean plate")
    # secant in log U_f vs log c (U_f ~ c^-1.56 on the paper-fidelity calibration grid)
    # with the chosen options, from the root chord of the previous (20 x 10, paper
    # scheme) configuration
    modes = base["n_out_of_plane"]
    cs, ufs = [0.3676], []
    for _ in range(5):
        m = DeltaWingModel(**{**base, "root_chord": cs[-1]})
        uf, ff = flutter_point(m, 20.0, 40.0)
        ufs.append(uf)
        print(
            f"  {modes} modes, root_chord {cs[-1]:.5f} m: U_f {uf:.4f} m/s, f_f {ff:.3f} Hz",
            flush=True,
        )
        if abs(ufs[-1] - TARGET_ONSET) < 5e-3:
            break
        slope = -1.56 if len(cs) < 2 else np.log(ufs[-1] / ufs[-2]) / np.log(cs[-1] / cs[-2])
        cs.append(cs[-1] * (TARGET_ONSET / ufs[-1]) ** (1.0 / slope))
    freqs = np.round(m.plate.frequencies_hz[:3], 3)
    print(f"{modes} modes, root_chord {cs[-1]:.5f} m: natural frequencies (Hz) {freqs}")


def section_rms(base: dict[str, Any] | None = None) -> None:
    base = base or converged_options()
    print(f"## rms: saturated rms_tip at U = {RMS_SPEEDS} m/s (mean plate)")
    head = " | ".join(f"rms_tip {u:g}" for u in RMS_SPEEDS)
    print(f"| refined | change | {head} | vs chosen | settle_time (s) | wall (s) |")
    print("|---|---|" + "---|" * len(RMS_SPEEDS) + "---|---|---|")
    ref = None
    for name, change in [("-", {})] + refinements(base):
        m = DeltaWingModel(**{**base, **change})
        m.warm_up()
        t0 = time.perf_counter()
        out = m.evaluate({"velocity": RMS_SPEEDS})
        r = np.asarray(out["rms_tip"])
        ref = r if ref is None else ref
        rel = ", ".join(f"{100 * (v / w - 1):+.2f}%" for v, w in zip(r, ref, strict=True))
        print(
            f"| {name} | {label(change)} | "
            + " | ".join(f"{v:.4f}" for v in r)
            + f" | {rel} | "
            + ", ".join(f"{v:.1f}" for v in out["settle_time"])
            + f" | {time.perf_counter() - t0:.0f} |",
            flush=True,
        )


def section_rms_next() -> None:
    # at the 3-mode calibration's chord, where it was run
    base = {**converged_options(), "root_chord": 0.369, "dt_factor": 0.125, "n_out_of_plane": 6}
    print("## rms_next: the same with dt_factor 0.125 and 6 modes, and its refinements")
    print("| change | " + " | ".join(f"rms_tip {u:g}" for u in RMS_SPEEDS) + " | wall (s) |")
    print("|---|" + "---|" * len(RMS_SPEEDS) + "---|")
    for change in ({}, {"dt_factor": 0.0625}, {"n_out_of_plane": 10}):
        m = DeltaWingModel(**{**base, **change})
        m.warm_up()
        t0 = time.perf_counter()
        out = m.evaluate({"velocity": RMS_SPEEDS})
        r = " | ".join(f"{v:.4f}" for v in out["rms_tip"])
        print(f"| {label(change)} | {r} | {time.perf_counter() - t0:.0f} |", flush=True)


def section_scheme() -> None:
    print(
        "## scheme: the step with time_scheme 'second-order' and 'mid-step-wake' (chord as chosen)"
    )
    print(
        "| scheme | change | states | U_f (m/s) | f_f (Hz) | "
        + " | ".join(f"rms_tip {u:g}" for u in RMS_SPEEDS)
    )
    print("|---|---|---|---|---|" + "---|" * len(RMS_SPEEDS))
    for scheme in ("second-order", "mid-step-wake"):
        base = {**converged_options(), "time_scheme": scheme}
        for change in ({}, {"dt_factor": base["dt_factor"] / 2}):
            m = DeltaWingModel(**{**base, **change})
            uf, ff = flutter_point(m, 20.0, 40.0)
            m.warm_up()
            out = m.evaluate({"velocity": RMS_SPEEDS})
            r = " | ".join(f"{v:.4f}" for v in out["rms_tip"])
            print(
                f"| {scheme} | {label(change)} | {m.linear.A.shape[0]} | {uf:.3f} | {ff:.3f} | {r} |",
                flush=True,
            )


def section_scheme_cost() -> None:
    base = {**converged_options(), "sim_time": 1.0}
    schemes = ("paper", "second-order", "mid-step-wake")
    models = {s: DeltaWingModel(**{**base, "time_scheme": s}) for s in schemes}
    for m in models.values():
        m.warm_up()
    best = dict.fromkeys(models, float("inf"))
    for _ in range(3):  # alternately, best of 3
        for s, m in models.items():
            t0 = time.perf_counter()
            m.evaluate({"velocity": [27.0] * 8})
            best[s] = min(best[s], time.perf_counter() - t0)
    print("## scheme_cost: 8 runs of 1 s at 27 m/s, best of 3 (s)")
    for s, t in best.items():
        print(f"{s}: {t:.2f} s ({t / best['paper']:.2f} x paper)")


def section_lattice() -> None:
    print("## lattice: chordwise panels at U dt = 1/80 root chord; 0.3724 m, 10 spanwise")
    print(
        "| time_scheme | n_chordwise | dt_factor | states | U_f (m/s) | "
        + " | ".join(f"rms_tip {u:g}" for u in RMS_SPEEDS)
        + " |"
    )
    print("|---|---|---|---|---|" + "---|" * len(RMS_SPEEDS))
    for scheme in ("mid-step-wake", "paper"):
        for nc in CHORDWISE:
            options = {**converged_options(), **LATTICE_BASE, "time_scheme": scheme}
            m = DeltaWingModel(**{**options, "n_chordwise": nc, "dt_factor": nc / 80})
            uf, _ = flutter_point(m, 20.0, 40.0)
            m.warm_up()
            r = " | ".join(f"{v:.4f}" for v in m.evaluate({"velocity": RMS_SPEEDS})["rms_tip"])
            print(
                f"| {scheme} | {nc} | {nc / 80:g} | {m.linear.A.shape[0]} | {uf:.3f} | {r} |",
                flush=True,
            )


def section_modes() -> None:
    base = {**converged_options(), "root_chord": 0.369}  # the 3-mode calibration's chord
    print("## modes: U_f and saturated rms_tip vs n_out_of_plane (the other options chosen)")
    print(
        "| n_out_of_plane | U_f (m/s) | f_f (Hz) | "
        + " | ".join(f"rms_tip {u:g}" for u in RMS_SPEEDS)
        + " | wall (s) |"
    )
    print("|---|---|---|" + "---|" * len(RMS_SPEEDS) + "---|")
    for n in MODES:
        m = DeltaWingModel(**{**base, "n_out_of_plane": n})
        uf, ff = flutter_point(m, 20.0, 40.0)
        m.warm_up()
        t0 = time.perf_counter()
        out = m.evaluate({"velocity": RMS_SPEEDS})
        r = " | ".join(f"{v:.4f}" for v in out["rms_tip"])
        print(f"| {n} | {uf:.3f} | {ff:.3f} | {r} | {time.perf_counter() - t0:.0f} |", flush=True)


SECTIONS = {
    "check": section_check,
    "scheme": section_scheme,
    "scheme_cost": section_scheme_cost,
    "timing": section_timing,
    "timing_diag": section_timing_diag,
    "crossover": section_crossover,
    "path": section_path,
    "flutter": section_flutter,
    "calib": section_calib,
    "rms": section_rms,
    "rms_next": section_rms_next,
    "modes": section_modes,
    "lattice": section_lattice,
}

if __name__ == "__main__":
    for arg in sys.argv[1:] or list(SECTIONS):
        SECTIONS[arg]()
