"""Scrambled Halton points (scipy.stats.qmc.Halton) mapped by inverse CDFs."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.stats import qmc

from uqcore.errors import UQInputError
from uqcore.params import RandomParameter
from uqcore.sampler import Sampler


class Halton(Sampler):
    """Scrambled Halton sequence; any size ``n``, seeded by a PCG64 generator."""

    name = "halton"

    def __init__(self) -> None:
        pass

    def sample(
        self, parameters: Sequence[RandomParameter], n: int | None = None, seed: int | None = 0
    ) -> NDArray[np.float64]:
        """Draw ``n`` points, physical units, shape (n, len(parameters))."""
        n = self.check_size(n)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise UQInputError("seed", f"must be a non-negative integer, got {seed!r}", "e.g. 0")
        if not parameters:
            raise UQInputError("random", "no random parameters given", "declare at least one")
        rng = np.random.Generator(np.random.PCG64(int(seed)))
        try:
            engine = qmc.Halton(len(parameters), scramble=True, rng=rng)
        except TypeError:  # scipy < 1.15
            engine = qmc.Halton(len(parameters), scramble=True, seed=rng)
        u = np.clip(engine.random(n), 2.0**-54, 1.0 - 2.0**-54)
        return np.column_stack([p.from_unit(u[:, j]) for j, p in enumerate(parameters)])
