"""Shared helpers of the suggest / acquisition tests: Monte Carlo candidates, model runs."""

from __future__ import annotations

import numpy as np


def candidates(d: int, n: int = 4000, seed: int = 7) -> np.ndarray:
    """``n`` candidates of ``d`` independent N(1, 0.1) inputs (the test models' scale)."""
    return 1.0 + 0.1 * np.random.default_rng(seed).standard_normal((n, d))


def run_model(model, X: np.ndarray) -> np.ndarray:
    """The model's output ``y`` at the rows of ``X`` (inputs ``x1``, ``x2``, ...)."""
    return model.evaluate({f"x{i + 1}": X[:, i] for i in range(X.shape[1])})["y"]
