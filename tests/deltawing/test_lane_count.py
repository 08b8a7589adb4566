"""The lanes a tile of the compiled loop (version 2) runs: the live samples, rounded up to
an even number only where the product takes samples in pairs (the exact lattice)."""

from __future__ import annotations

import numpy as np
from uq_deltawing import loop_kernel
from uq_deltawing.model import DeltaWingModel


def _corrector_lanes(model: DeltaWingModel, n: int) -> tuple[int, int]:
    """Lanes run in corrector passes and, of those, the lanes still open (STATS[0], [1])
    over one march of ``n`` samples."""
    rng = np.random.default_rng(3)
    batch = model.prepare_inputs(
        {"thickness": rng.normal(0.0016, 8e-5, n), "velocity": rng.uniform(24.0, 30.0, n)}
    )
    before = loop_kernel.STATS.copy()
    model.march(batch)
    run, still_open = (loop_kernel.STATS - before)[:2]
    return int(run), int(still_open)


def test_a_rom_sample_alone_runs_one_lane() -> None:
    """The rom (one-block history, the product across the lanes): a sample alone runs one
    lane, no padding lane, so every lane of a corrector pass is open."""
    model = DeltaWingModel(aero="rom", rom_states=13, n_chordwise=4, n_spanwise=4,
                           sim_time=0.08, rms_fraction=1.0)  # fmt: skip
    assert loop_kernel.VERSION == 2
    run, still_open = _corrector_lanes(model, 1)
    assert still_open > 0
    assert run == still_open


def test_the_exact_lattice_still_pairs_a_lone_sample() -> None:
    """The exact lattice's product takes samples in pairs: a sample alone runs two lanes
    (the second masked out, never open)."""
    model = DeltaWingModel(n_chordwise=4, n_spanwise=4, sim_time=0.08, rms_fraction=1.0)
    run, still_open = _corrector_lanes(model, 1)
    assert still_open > 0
    assert run == 2 * still_open
