"""The ``delta-wing`` model: the nonlinear aeroelastic delta wing of Attar & Dowell (2006).

Joins the cantilevered von Karman plate (:mod:`uq_deltawing.structure`) and the unsteady
vortex lattice (:mod:`uq_deltawing.vlm`) through the coupled time march
(:mod:`uq_deltawing.coupled`) and the discrete-time flutter analysis
(:mod:`uq_deltawing.flutter`). Inputs per sample: ``thickness`` h (m), ``youngs_modulus``
E (Pa), ``velocity`` U (m/s). The paper's output is ``rms_tip``, the rms of the tip
deflection over h during the last quarter of a 2 s simulation.

The aerodynamics is the exact vortex-lattice recursion, or with ``aero = "rom"`` its
balanced residualization with ``rom_states`` states (:mod:`uq_deltawing.rom`,
``docs/rom.md``).

Coupling (contract ``docs/dev/deltawing-interfaces.md``): the effective angle at the
collocation points is ``[1 | -dphi/dx | -phi] @ [alpha, h qb, (h/U) qb']`` and the
generalized force is ``f_o = 0.5 rho_air U^2 / (rho_plate h^2 c^2) * sum_j phi_o(x_j)
S_j dCp_j`` over the force points x_j (areas S_j).
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Mapping
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uq_deltawing import coupled, flutter, hamming
from uq_deltawing.blas import single_threaded
from uq_deltawing.geometry import (
    CLAMP_END,
    CLAMP_START,
    DAMPING_RATIO,
    DENSITY,
    POISSON,
    ROOT_CHORD,
    THICKNESS,
    YOUNGS_MODULUS,
    DeltaWingGeometry,
)
from uqcore.errors import UQInputError
from uqcore.model import InputSpec, Model, ModelOutputs, OutputSpec
from uqcore.options import (
    DEFAULT_MAX_STEPS,
    as_bool,
    as_choice,
    as_float,
    as_int,
    as_optional,
    check_saturation_cap,
    check_steps,
    saturation_options,
)

Array = NDArray[np.float64]

#: Threads marching chunks of a batch concurrently (environment, not an option, because it
#: never changes results): ``UQCORE_DELTAWING_THREADS``, default 1.
THREADS_ENV = "UQCORE_DELTAWING_THREADS"


def threads_from_env() -> int:
    """The thread count of ``UQCORE_DELTAWING_THREADS`` (1 when unset), checked."""
    text = os.environ.get(THREADS_ENV, "1").strip() or "1"
    try:
        value = int(text)
    except ValueError:
        value = 0
    if not 1 <= value <= 1024:
        raise UQInputError(
            THREADS_ENV, f"must be a whole number of threads, got {text!r}", "e.g. 4, or unset it"
        )
    return value


#: Bounds of the discretization options: well above any converged setting, low enough
#: that a typo (``n_spanwise = 1e9``) fails at once instead of exhausting memory.
MAX_PANELS = 200
MAX_MODES = 100
MAX_MESH = 200
MAX_DT_FACTOR = 10.0
#: Largest ``omega_dt_max``: Hamming's method (iterated corrector) is unstable beyond
#: about 0.75 on the imaginary axis; 0.7 keeps a margin.
MAX_OMEGA_DT = 0.7

#: Aerodynamics of the model: the exact vortex-lattice recursion, or its balanced
#: reduction (:mod:`uq_deltawing.rom`, ``docs/rom.md``).
AERO_MODELS = ("exact", "rom")
#: States of the reduced aerodynamics when ``aero = "rom"`` and ``rom_states`` is not
#: given (the smallest count meeting the accuracy criterion of ``docs/rom.md``).
DEFAULT_ROM_STATES = 24

#: Sea-level ISA air density (kg/m^3), ICAO Standard Atmosphere (Doc 7488); the Duke
#: low-speed wind tunnel runs at ambient, near-sea-level conditions.
AIR_DENSITY = 1.225


class SubstepLoadWarning(UserWarning):
    """A run took structural substeps with the load held over them (``substep_load =
    "hold"``), which misplaces the load in time: set ``substep_load = "linear"``."""


class DeltaWingModel(Model):
    """Nonlinear aeroelastic delta wing: von Karman plate + unsteady vortex lattice.

    Parameters
    ----------
    root_chord, clamp_start, clamp_end
        Planform (m) and clamped root segment (fractions of the root chord from the apex).
    density, poisson, damping_ratio
        Plate density (kg/m^3), Poisson ratio, modal damping ratio.
    n_out_of_plane, n_in_plane
        Bending modes kept; membrane modes used in the static condensation.
    n_chordwise, n_spanwise, wake_chords
        Vortex lattice (``n_chordwise * n_spanwise`` rings) and wake length (root chords).
    air_density
        kg/m^3.
    angle_of_attack
        Steady angle of attack, degrees.
    sim_time
        Simulated time (s), or ``"saturate"``: march each sample until its limit cycle
        has settled, at most ``max_sim_time`` s (a sample that never settles has the
        fixed-time outputs of ``max_sim_time``); see "Running to saturation" in
        ``docs/coupled.md``.
    rms_fraction
        The final fraction of the simulated time used for the outputs.
    dt_factor
        Step length ``U dt`` in root panel chords (1: the paper's dt = panel chord / U),
        at most 10.
    max_steps
        Most time steps one sample may take (``sim_time U / step length`` at the highest
        velocity, 200 m/s; ``max_sim_time`` when marching to saturation); more is refused when the model is built, so a mistyped
        ``sim_time`` cannot run for days.
    subiteration_tol, max_subiterations
        Fluid-structure subiteration: the relative change of the generalized forces that
        ends it, and the cap on its corrector passes after the first corrector value (0:
        Hamming's classical PMECME, two derivatives per structural step instead of three
        or more, stable to ``omega dt`` 0.68 at the default damping, 0.78 with one pass).
    omega_dt_max
        Largest ``omega_max s dt`` of one structural step, in (0, 0.7]: a sample whose
        aerodynamic step exceeds it takes ``ceil(omega_max s dt / omega_dt_max)``
        structural substeps per aerodynamic step (Hamming's method is unstable beyond
        about 0.75 on the imaginary axis); default 0.5. With the default
        ``substep_load = "linear"`` ``rms_tip`` converges in it (0.1-0.4 % from 0.25 at
        0.5, high fidelity); with ``"hold"`` it moves with the substep count
        (``docs/performance.md``); the flutter analysis does not use it.
    substep_load
        The wake part of the load over those substeps: ``"linear"`` (the default,
        interpolated from the step's start to its end, so that ``rms_tip`` converges in
        ``omega_dt_max``; ``docs/coupled.md``) or ``"hold"`` (its value at the step's
        end for every substep, a first-order timing error of the load: the default
        before numerics revision 2, kept to reproduce earlier results; it warns when a
        sample takes substeps). With one substep both give the same bits (the paper's
        studies and the converged wing take one).
    initial_disturbance
        Initial tip deflection over h, in the first mode shape (at rest otherwise).
    compute_flutter
        Also return ``flutter_speed`` and ``flutter_frequency_hz`` per sample (linear
        eigenvalue analysis, a few seconds per distinct thickness at the paper's lattice, about
        25 s on the converged one (sparse shift-invert beyond 800 states), at most 12 solves per
        batch (Chebyshev interpolation in h beyond); off by default so that
        ``evaluate`` stays a pure time march).
    record_history
        Also return ``time_history`` (b, steps + 1, s), ``tip_history`` (w_tip / h) and
        ``q_history`` (b, steps + 1, n); NaN after a sample's last step.
    mesh
        Finite-element mesh of the plate (root divisions); ``None`` for the structure
        module's default.
    inplane
        ``"modes"`` (the paper: condensation on ``n_in_plane`` membrane modes) or
        ``"full"`` (condensation in the whole membrane FE space, the converged limit).
    kernel
        Step kernel of the time march: ``"simd"`` (vectorized over samples, the default)
        or ``"scalar"`` (one loop per sample, its reference); the same results to
        round-off, each bit-identical whatever the batch.
    max_sim_time
        Cap on the simulated time of ``sim_time = "saturate"`` (s).
    saturation_tol
        Settled when the last ``saturation_cycles + 1`` tip maxima differ by at most this
        fraction of the largest; the outputs ``settled`` (1 or 0) and ``settle_time`` (s;
        the cap when not settled) say whether and when.
    saturation_cycles
        Cycles compared, and the outputs are over.
    saturation_floor
        Settled (decayed) when a whole cycle stays below this ``|w_tip / h|``.
    aero
        ``"exact"`` (the vortex-lattice recursion, the default) or ``"rom"`` (its balanced
        residualization with ``rom_states`` states, built once per lattice and mode set
        and cached on disk; errors against exact in ``docs/rom.md``).
    rom_states
        States of the reduced aerodynamics (``aero = "rom"`` only), from 1 to the order
        of the exact recursion; default 24. Counts above the numerical minimal order of the
        recursion give that order.
    time_scheme
        Time discretization of the vortex lattice: ``"paper"`` (the default; first order in
        ``dt_factor``) or ``"second-order"`` (3-point dGamma/dt in the unsteady Bernoulli
        term and the shed vortex half a step behind the trailing-edge ring;
        ``docs/aerodynamics.md``); ``"bdf2-load"`` and ``"mid-step-wake"`` are each half of
        it alone. ``"mid-step-wake"`` keeps the paper's state size and cost and, on the
        converged wing, gives the flutter speed and ``rms_tip`` of ``"second-order"``
        (which costs 2.2-2.7 times per step; ``docs/converged.md``). The march, the
        flutter analysis and the ROM all take it through the recursion.
    """

    name = "delta-wing"
    non_result_options = ("max_steps",)
    #: 1: the plate modes from a fixed ARPACK start vector and one BLAS thread; above 4
    #: modes the blocked structural derivative (round-off). 2: the load interpolated over
    #: the structural substeps by default (``substep_load = "linear"``; evaluations that
    #: take one substep, the paper's studies among them, give the same bits).
    numerics_revision = 2
    inputs = (
        InputSpec("thickness", "m", THICKNESS, 1e-5, 0.05, "plate thickness h"),
        InputSpec("youngs_modulus", "Pa", YOUNGS_MODULUS, 1e6, 1e12, "Young's modulus E"),
        InputSpec("velocity", "m/s", 27.0, 0.5, 200.0, "free-stream speed U"),
    )
    outputs = (
        OutputSpec("rms_tip", "1", "rms of tip deflection / h over the last rms_fraction"),
        OutputSpec("peak_tip", "1", "max |tip deflection| / h over the same window"),
        OutputSpec("lco_frequency_hz", "Hz", "tip oscillation frequency in the window (0: none)"),
        OutputSpec("flutter_speed", "m/s", "linear flutter speed (compute_flutter=True)"),
        OutputSpec("flutter_frequency_hz", "Hz", "linear flutter frequency (compute_flutter=True)"),
        OutputSpec("settled", "1", "1 where the limit cycle settled (sim_time='saturate')"),
        OutputSpec("settle_time", "s", "time it settled, else the cap (sim_time='saturate')"),
    )

    def __init__(
        self,
        root_chord: float = ROOT_CHORD,
        clamp_start: float = CLAMP_START,
        clamp_end: float = CLAMP_END,
        density: float = DENSITY,
        poisson: float = POISSON,
        damping_ratio: float = DAMPING_RATIO,
        n_out_of_plane: int = 3,
        n_in_plane: int = 10,
        n_chordwise: int = 10,
        n_spanwise: int = 10,
        wake_chords: float = 3.0,
        air_density: float = AIR_DENSITY,
        angle_of_attack: float = 0.0,
        sim_time: float = 2.0,
        rms_fraction: float = 0.25,
        dt_factor: float = 1.0,
        max_steps: int = DEFAULT_MAX_STEPS,
        subiteration_tol: float = 1e-6,
        max_subiterations: int = 10,
        omega_dt_max: float = coupled.OMEGA_DT_MAX,
        substep_load: str = coupled.SUBSTEP_LOAD,
        initial_disturbance: float = 0.1,
        compute_flutter: bool = False,
        record_history: bool = False,
        mesh: int | None = None,
        inplane: str = "modes",
        kernel: str = "simd",
        max_sim_time: float = 60.0,
        saturation_tol: float = 1e-4,
        saturation_cycles: int = 5,
        saturation_floor: float = 1e-4,
        aero: str = "exact",
        rom_states: int | None = None,
        time_scheme: str = "paper",
    ) -> None:
        o = "options."
        self.root_chord = as_float(root_chord, o + "root_chord", low=0.0, low_open=True)
        self.clamp_start = as_float(clamp_start, o + "clamp_start")
        self.clamp_end = as_float(clamp_end, o + "clamp_end")
        self.density = as_float(density, o + "density", low=0.0, low_open=True)
        self.poisson = as_float(poisson, o + "poisson", low=-1.0, high=0.5, low_open=True)
        self.damping_ratio = as_float(damping_ratio, o + "damping_ratio")
        self.n_out_of_plane = as_int(n_out_of_plane, o + "n_out_of_plane", low=1, high=MAX_MODES)
        self.n_in_plane = as_int(n_in_plane, o + "n_in_plane", low=1, high=MAX_MODES)
        self.n_chordwise = as_int(n_chordwise, o + "n_chordwise", low=1, high=MAX_PANELS)
        self.n_spanwise = as_int(n_spanwise, o + "n_spanwise", low=1, high=MAX_PANELS)
        self.wake_chords = as_float(
            wake_chords, o + "wake_chords", low=0.0, high=100.0, low_open=True
        )
        self.air_density = as_float(air_density, o + "air_density")
        self.angle_of_attack = as_float(angle_of_attack, o + "angle_of_attack")
        if isinstance(sim_time, str):
            self.sim_time: float | str = as_choice(sim_time, o + "sim_time", ("saturate",))
        else:
            self.sim_time = as_float(sim_time, o + "sim_time")
        self.max_sim_time = as_float(max_sim_time, o + "max_sim_time", low=0.0, low_open=True)
        self.saturation_tol, self.saturation_cycles, self.saturation_floor = saturation_options(
            saturation_tol, saturation_cycles, saturation_floor, o
        )
        self.rms_fraction = as_float(rms_fraction, o + "rms_fraction")
        self.dt_factor = as_float(
            dt_factor, o + "dt_factor", low=0.0, high=MAX_DT_FACTOR, low_open=True
        )
        self.max_steps = as_int(max_steps, o + "max_steps", low=1)
        self.subiteration_tol = as_float(subiteration_tol, o + "subiteration_tol")
        self.max_subiterations = as_int(
            max_subiterations, o + "max_subiterations", low=0, high=1000
        )
        self.omega_dt_max = as_float(
            omega_dt_max, o + "omega_dt_max", low=0.0, high=MAX_OMEGA_DT, low_open=True
        )
        self.substep_load = as_choice(substep_load, o + "substep_load", coupled.SUBSTEP_LOADS)
        self.initial_disturbance = as_float(initial_disturbance, o + "initial_disturbance")
        self.compute_flutter = as_bool(compute_flutter, o + "compute_flutter")
        self.record_history = as_bool(record_history, o + "record_history")
        self.mesh = as_optional(mesh, as_int, o + "mesh", low=2, high=MAX_MESH)
        self.inplane = as_choice(inplane, o + "inplane", ("modes", "full"))
        self.kernel = as_choice(kernel, o + "kernel", coupled.KERNELS)
        from uq_deltawing.vlm import TIME_SCHEMES

        self.time_scheme = as_choice(time_scheme, o + "time_scheme", TIME_SCHEMES)
        # the option ``aero`` is held as ``aero_kind``: ``self.aero`` is the recursion itself
        self.aero_kind = as_choice(aero, o + "aero", AERO_MODELS)
        if self.aero_kind == "exact" and rom_states is not None:
            raise UQInputError(
                o + "rom_states",
                f"is only used with aero = 'rom', got {rom_states!r} with aero = 'exact'",
                "set aero = 'rom' or drop rom_states",
            )
        self.rom_states: int | None = None
        if self.aero_kind == "rom":
            self.rom_states = as_int(
                DEFAULT_ROM_STATES if rom_states is None else rom_states,
                o + "rom_states",
                low=1,
                high=self.exact_order,
            )
        self._validate()

    def _validate(self) -> None:
        checks = [
            ("air_density", self.air_density > 0, "must be positive", "sea level is 1.225 kg/m^3"),
            ("damping_ratio", 0 <= self.damping_ratio < 1, "must lie in [0, 1)", "use e.g. 0.01"),
            ("sim_time", self.time_span > 0, "must be positive", "the paper uses 2.0 s"),
            ("rms_fraction", 0 < self.rms_fraction <= 1, "must lie in (0, 1]", "the paper uses 0.25"),
            ("subiteration_tol", self.subiteration_tol > 0, "must be positive", "use e.g. 1e-6"),
            ("max_subiterations", self.max_subiterations >= 0, "must be >= 0", "use e.g. 10 (0: no corrector pass)"),
            ("angle_of_attack", abs(self.angle_of_attack) < 30, "must be a small angle in degrees", "use e.g. 1.0"),
            ("initial_disturbance", np.isfinite(self.initial_disturbance), "must be finite", "use e.g. 0.1"),
            ("inplane", self.inplane in ("modes", "full"), "must be 'modes' or 'full'", "use 'modes' (the paper)"),
        ]  # fmt: skip
        for field_, ok, problem, fix in checks:
            if not ok:
                raise UQInputError(
                    f"options.{field_}", f"{problem}, got {getattr(self, field_)!r}", fix
                )
        if self.max_subiterations == 0:
            limit = hamming.stability_limit(self.damping_ratio, 0)
            if self.omega_dt_max > limit:
                raise UQInputError(
                    "options.omega_dt_max",
                    f"{self.omega_dt_max!r} is above {limit:.4f}, where Hamming's scheme "
                    f"with no corrector pass (max_subiterations = 0) grows a mode of "
                    f"damping_ratio {self.damping_ratio:g}",
                    f"set omega_dt_max <= {math.floor(limit * 1e3) / 1e3:g} or "
                    "max_subiterations >= 1",
                )
        self.geometry  # noqa: B018 - validates root_chord and the clamp
        threads_from_env()
        # the most steps one sample takes: at the highest velocity, dt = step length / U
        u_max = max(float(spec.upper or 0.0) for spec in self.inputs if spec.name == "velocity")
        step_length = self.dt_factor * self.root_chord / self.n_chordwise
        name = "max_sim_time" if self.saturate else "sim_time"
        check_steps(
            self.time_span * u_max / step_length,
            "options." + name,
            self.max_steps,
            f"one run at {u_max:g} m/s ({name} * U / step length)",
        )
        if self.saturate:
            self._check_cap()

    @property
    def saturate(self) -> bool:
        """Whether samples march to saturation (``sim_time = "saturate"``)."""
        return self.sim_time == "saturate"

    @property
    def time_span(self) -> float:
        """Simulated time of a run (s): ``sim_time``, or the cap ``max_sim_time``."""
        return self.max_sim_time if isinstance(self.sim_time, str) else self.sim_time

    def _check_cap(self) -> None:
        """Refuse a cap too short to compare the cycles: at least ``saturation_cycles + 1``
        periods of the first natural mode at the reference plate (the limit cycle is
        faster: the first two modes coalesce)."""
        check_saturation_cap(
            self.max_sim_time,
            self.saturation_cycles,
            float(self.plate.frequencies_hz[0]),
            "options.max_sim_time",
            example=60,
        )

    _CACHED = ("geometry", "plate", "vlm", "exact_aero", "aero", "structure", "linear")

    def __getstate__(self) -> dict[str, Any]:
        """Options only: the precomputation is rebuilt lazily (modes from the disk cache),
        so a model ships to worker processes cheaply and without unpicklable FE objects."""
        return {k: v for k, v in self.__dict__.items() if k not in self._CACHED}

    def get_options(self) -> dict[str, Any]:
        """The constructor options (``aero`` is held as ``aero_kind``)."""
        return {
            name: self.aero_kind if name == "aero" else getattr(self, name)
            for name in self.option_names()
        }

    def result_options(self) -> dict[str, Any]:
        """:meth:`uqcore.model.Model.result_options`, without ``aero`` and ``rom_states``
        when the aerodynamics is exact: evaluations stored before these options existed
        keep their keys."""
        opts = super().result_options()
        if self.aero_kind == "exact":
            opts.pop("aero")
            opts.pop("rom_states")
        if self.time_scheme == "paper":
            opts.pop("time_scheme")
        if self.omega_dt_max == coupled.OMEGA_DT_MAX:
            opts.pop("omega_dt_max")
        if self.substep_load == coupled.SUBSTEP_LOAD:
            opts.pop("substep_load")
        return opts

    @property
    def exact_order(self) -> int:
        """States of the exact aerodynamic recursion: the ``1 + 2n`` previous inputs and
        ``n_wake + 1`` shed trailing-edge rows (the upper bound of ``rom_states``); with the
        3-point dGamma/dt one row more, each with ``n`` projected input entries besides."""
        from uq_deltawing.vlm import delta_wing_lattice
        from uq_deltawing.wake import n_wake_rows

        lat = delta_wing_lattice(self.root_chord, self.n_chordwise, self.n_spanwise)
        n_wake = n_wake_rows(
            self.wake_chords, lat.reference_chord, self.dt_factor * lat.root_panel_chord
        )
        if self.time_scheme in ("second-order", "bdf2-load"):
            return (
                1 + 2 * self.n_out_of_plane + (n_wake + 2) * (lat.n_spanwise + self.n_out_of_plane)
            )
        return 1 + 2 * self.n_out_of_plane + (n_wake + 1) * lat.n_spanwise

    # -- precomputation (cached per instance; modes and influence matrices on disk) -------
    @cached_property
    def geometry(self) -> DeltaWingGeometry:
        """The planform and clamp."""
        return DeltaWingGeometry(self.root_chord, self.clamp_start, self.clamp_end)

    @cached_property
    @single_threaded
    def plate(self) -> Any:
        """Structural modal model at the mean (reference) thickness and modulus."""
        from uq_deltawing.structure import plate_model

        kw: dict[str, Any] = {} if self.mesh is None else {"mesh": self.mesh}
        if self.inplane != "modes":
            kw["inplane"] = self.inplane
        return plate_model(
            self.geometry,
            density=self.density,
            poisson=self.poisson,
            n_out_of_plane=self.n_out_of_plane,
            n_in_plane=self.n_in_plane,
            thickness_ref=THICKNESS,
            youngs_modulus_ref=YOUNGS_MODULUS,
            **kw,
        )

    @cached_property
    @single_threaded
    def vlm(self) -> Any:
        """The unsteady vortex lattice on the half wing (mirror image at the root)."""
        from uq_deltawing.vlm import UnsteadyVLM, delta_wing_lattice

        lattice = delta_wing_lattice(self.root_chord, self.n_chordwise, self.n_spanwise)
        return UnsteadyVLM(
            lattice,
            wake_chords=self.wake_chords,
            dt_factor=self.dt_factor,
            time_scheme=self.time_scheme,
        )

    @cached_property
    @single_threaded
    def exact_aero(self) -> Any:
        """The exact aerodynamic recursion (:class:`uq_deltawing.vlm.AeroRecursion`) with
        the modal inputs and outputs."""
        lat = self.vlm.lattice
        cx, cy = lat.collocation[:, 0], lat.collocation[:, 1]
        phi_c = self.plate.shapes(cx, cy)
        dphidx, _ = self.plate.slopes(cx, cy)
        ones = np.ones((lat.n_panels, 1))
        input_angles = np.hstack([ones, -dphidx, -phi_c])
        phi_f = self.plate.shapes(lat.force_points[:, 0], lat.force_points[:, 1])
        output_weights = phi_f * lat.panel_area[:, None]
        return self.vlm.reduced(input_angles, output_weights)

    @cached_property
    @single_threaded
    def aero(self) -> Any:
        """The aerodynamics the march and the flutter analysis use: :attr:`exact_aero`, or
        (``aero = "rom"``) its ``rom_states``-state balanced residualization
        (:class:`uq_deltawing.rom.ReducedAero`; the balancing is cached on disk)."""
        if self.aero_kind == "exact":
            return self.exact_aero
        from uq_deltawing import rom

        try:
            bal = rom.cached_balance(*self.exact_aero.dense())
        except ValueError as exc:
            raise UQInputError(
                "options.aero", f"no reduced model of this lattice: {exc}", "use aero = 'exact'"
            ) from None
        return rom.reduce(bal, int(self.rom_states or DEFAULT_ROM_STATES), "residualize")

    @cached_property
    def structure(self) -> coupled.Structure:
        """Reference modal data for the march."""
        c = self.root_chord
        tip = self.plate.shapes(np.array([c]), np.array([c]))[0]
        return coupled.Structure(
            omega=np.asarray(self.plate.omega, dtype=float),
            cubic=np.asarray(self.plate.cubic, dtype=float),
            damping_ratio=self.damping_ratio,
            tip_shape=np.asarray(tip, dtype=float),
        )

    @property
    def load_factor(self) -> float:
        """``0.5 rho_air / (rho_plate c^2)``: the force factor is ``load_factor U^2 / h^2``."""
        return 0.5 * self.air_density / (self.density * self.root_chord**2)

    @cached_property
    @single_threaded
    def linear(self) -> flutter.LinearCoupling:
        """The linearized coupled system for the flutter analysis."""
        A, B, C, D = self.aero.dense()
        return flutter.LinearCoupling(
            omega=self.structure.omega,
            damping_ratio=self.damping_ratio,
            A=A,
            B=B,
            C=C,
            D=D,
            step_length=float(self.vlm.step_length),
            load_factor=self.load_factor,
        )

    # -- evaluation -----------------------------------------------------------------------
    def warm_up(self) -> None:
        """Build modes and the aerodynamic recursion and compile the march (a 10-step run)."""
        batch = self.prepare_inputs({})
        self.march(batch, sim_time=10 * self.vlm.step_length / float(batch["velocity"][0]))

    def march(
        self, batch: Mapping[str, Array], record: bool = False, sim_time: float | None = None
    ) -> coupled.MarchResult:
        """Run the coupled time march for prepared inputs (arrays of equal length)."""
        h = np.asarray(batch["thickness"], dtype=float)
        E = np.asarray(batch["youngs_modulus"], dtype=float)
        U = np.asarray(batch["velocity"], dtype=float)
        st = self.structure
        q0 = np.zeros((h.shape[0], st.n_modes))
        q0[:, 0] = self.initial_disturbance / st.tip_shape[0]
        return coupled.march(
            st,
            self.aero,
            scale=self.plate.scale(h, E),
            thickness=h,
            velocity=U,
            force_factor=self.load_factor * U**2 / h**2,
            step_length=float(self.vlm.step_length),
            sim_time=self.time_span if sim_time is None else sim_time,
            rms_fraction=self.rms_fraction,
            angle_of_attack=np.deg2rad(self.angle_of_attack),
            q0=q0,
            subiteration_tol=self.subiteration_tol,
            max_subiterations=self.max_subiterations,
            omega_dt_max=self.omega_dt_max,
            substep_load=self.substep_load,
            record=record,
            threads=threads_from_env(),
            kernel=self.kernel,
            saturate=self.saturate and sim_time is None,
            saturation_tol=self.saturation_tol,
            saturation_cycles=self.saturation_cycles,
            saturation_floor=self.saturation_floor,
        )

    def _evaluate(self, batch: dict[str, Array]) -> Mapping[str, Array]:
        res = self.march(batch, record=self.record_history)
        if self.substep_load == "hold" and res.substeps is not None and res.substeps.max() > 1:
            warnings.warn(
                f"{int((res.substeps > 1).sum())} of {res.substeps.size} samples took "
                f"{int(res.substeps.max())} structural substeps per aerodynamic step with "
                "options.substep_load = 'hold', which applies the step's end load to every "
                "substep (at high fidelity rms_tip moved by up to 160% with the substep "
                "count); set options.substep_load = 'linear' (docs/performance.md)",
                SubstepLoadWarning,
                stacklevel=2,
            )
        out: dict[str, Any] = {
            "rms_tip": res.rms_tip,
            "peak_tip": res.peak_tip,
            "lco_frequency_hz": res.lco_frequency_hz,
        }
        if res.settled is not None:
            out["settled"] = res.settled.astype(float)
            out["settle_time"] = res.settle_time
        if self.compute_flutter:
            uf, ff = self.flutter_speeds(batch["thickness"], batch["youngs_modulus"])
            out["flutter_speed"], out["flutter_frequency_hz"] = uf, ff
        if self.record_history:
            steps = res.q_history.shape[0]
            out["time_history"] = np.arange(steps)[None, :] * res.dt[:, None]
            out["tip_history"] = res.tip_history.T.copy()
            out["q_history"] = res.q_history.transpose(1, 0, 2).copy()
        return ModelOutputs(out, failures=res.failures)

    @single_threaded
    def flutter_speeds(self, thickness: Array, youngs_modulus: Array) -> tuple[Array, Array]:
        """Per-sample linear flutter speed (m/s) and frequency (Hz); NaN when none < 200 m/s."""
        return flutter.flutter_speeds(
            self.linear,
            self.plate.scale,
            np.asarray(thickness, dtype=float),
            np.asarray(youngs_modulus, dtype=float),
            YOUNGS_MODULUS,
            method="auto",
        )

    # -- reporting ------------------------------------------------------------------------
    @single_threaded
    def diagnostics(self, inputs: Mapping[str, float] | None = None) -> dict[str, Any]:
        """Frequencies, lift slope, linear flutter speed and frequency at ``inputs``.

        The flutter point takes the dense eigenvalue solve on small lattices and
        shift-invert Arnoldi on large ones (``method = "auto"`` of
        :func:`uq_deltawing.flutter.flutter_point`).
        """
        batch = self.prepare_inputs({k: [v] for k, v in (inputs or {}).items()})
        h = float(batch["thickness"][0])
        E = float(batch["youngs_modulus"][0])
        s = float(self.plate.scale(h, E))
        fp = flutter.flutter_point(self.linear, s, h, method="auto")
        g = self.geometry
        return {
            "natural_frequencies_hz": (np.asarray(self.plate.frequencies_hz) * s).tolist(),
            "steady_lift_slope_per_rad": float(self.vlm.steady_lift_slope()),
            "linear_flutter_speed": fp.speed,
            "flutter_frequency_hz": fp.frequency_hz,
            "time_step_s_at_velocity": float(self.vlm.step_length / batch["velocity"][0]),
            "wake_rows": int(self.vlm.n_wake),
            "geometry": {
                "root_chord_m": g.root_chord,
                "semi_span_m": g.semi_span,
                "half_wing_area_m2": g.area,
                "clamp_start": g.clamp_start,
                "clamp_end": g.clamp_end,
            },
            "material": {
                "thickness_m": h,
                "youngs_modulus_pa": E,
                "density_kg_m3": self.density,
                "poisson": self.poisson,
                "damping_ratio": self.damping_ratio,
            },
            "air_density_kg_m3": self.air_density,
        }
