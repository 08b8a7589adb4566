"""DirectionalOnset: a boundary curved along a direction; exact statistics against Monte Carlo."""

import numpy as np
import pytest
from uq_testmodels.directional import DirectionalOnset
from uq_testmodels.onset import OnsetModel

from uqcore.errors import UQInputError
from uqcore.params import RandomParameter


def _model(dim, **params):
    cls = type(f"Dir{dim}D", (DirectionalOnset,), {"name": "dir", "dim": dim, "_defaults": {}})
    return cls(**params)


def _inputs(mean, std):
    return [
        RandomParameter(f"x{i + 1}", "normal", {"mean": float(m), "std": float(s)})
        for i, (m, s) in enumerate(zip(mean, std))
    ]


@pytest.mark.parametrize("onset", ["jump", "sqrt", "saturating"])
def test_exact_statistics_match_monte_carlo_in_4d(onset):
    rng = np.random.default_rng(["jump", "sqrt", "saturating"].index(onset))
    w, v = 10 * rng.standard_normal(4), rng.standard_normal(4)
    params = dict(onset=onset, weights=w, curvature=40.0, offset=0.3, height=1.3)
    model = _model(4, direction=v, **params)
    mean, std = np.array([1.0, 1.02, 0.99, 1.0]), np.array([0.1, 0.07, 0.12, 0.05])
    random = _inputs(mean, std)
    n = 200_000
    X = mean + std * rng.standard_normal((n, 4))
    y = model.evaluate({f"x{i + 1}": X[:, i] for i in range(4)})["y"]
    flat = _model(4, direction=v, **(params | {"curvature": 0.0}))
    for level in (0.005, 0.5, 1.0):
        p = model.exceedance(level, random)
        assert 0.05 < p < 0.95
        tol = 4.5 * np.sqrt(p * (1 - p) / n)
        assert abs(np.mean(y > level) - p) < tol, (level, p)
        # the curvature moves P by far more than the tolerance: a check that can fail
        assert abs(flat.exceedance(level, random) - p) > 10 * tol
    assert abs(y.mean() - model.mean(random)) < 4.5 * y.std() / np.sqrt(n)


def test_direction_along_x1_is_the_onset_model():
    params = dict(onset="sqrt", weights=[6.0, 8.0, -4.0, 3.0], curvature=30.0, offset=0.8)
    plain = type("P4", (OnsetModel,), {"name": "p", "dim": 4, "_defaults": {}})(**params)
    model = _model(4, direction=[2.0, 0.0, 0.0, 0.0], **params)  # normalized to e1
    X = 1 + 0.1 * np.random.default_rng(3).standard_normal((50, 4))
    np.testing.assert_allclose(model.margin(X), plain.margin(X), atol=1e-12)
    random = _inputs([1.0, 1.01, 0.98, 1.0], [0.1, 0.08, 0.12, 0.06])
    for level in (0.2, 0.5, 1.0):
        assert model.exceedance(level, random) == pytest.approx(
            plain.exceedance(level, random), abs=1e-9
        )
    assert model.mean(random) == pytest.approx(plain.mean(random), abs=1e-9)


@pytest.mark.parametrize("direction", [[0.0, 0.0, 0.0, 0.0], [1.0, 2.0], ["a", 1, 1, 1]])
def test_bad_direction(direction):
    with pytest.raises(UQInputError, match=r"^model\.dir\.direction: "):
        _model(4, direction=direction, onset="sqrt", weights=[1, 1, 1, 1], curvature=1, offset=0)
