"""The exceedance acquisition and the Gaussian-process region 2 of the two-region surrogates."""

import warnings

import numpy as np
import pytest
from design_helpers import candidates, run_model

import uqcore
from uqcore.errors import UQInputError
from uqcore.params import RandomParameter


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


# the boundary (x1 = 1.05) settled by runs on both sides of it, region 2 sparse
X_BEND = np.array([0.8, 0.9, 1.0, 1.045, 1.055, 1.1, 1.3])[:, None]


@pytest.mark.parametrize("region2_model", ["auto", "gp"])
def test_exceedance_acquisition_runs_at_the_level_crossing_of_a_bending_branch(region2_model):
    model = uqcore.load_model("bending-onset")
    level = 1.35  # crossed on the bend's second rise, between the runs at 1.1 and 1.3
    x_level = 1.0 + (model.margin_at(level) + 0.5) / 10.0
    assert 1.1 < x_level < 1.3
    C = candidates(1)
    y = run_model(model, X_BEND)
    s = uqcore.load_surrogate(
        "two-region-quadratic", region2_model=region2_model, acquisition="exceedance"
    )
    (k,) = s.suggest(X_BEND, y, C, n=1, levels=[level])
    # between the runs that bracket the true crossing, where the fit crosses the level
    assert 1.1 < C[k, 0] < 1.3
    assert abs(s.predict(C[k : k + 1])[0] - level) < 0.1
    # one estimate of the error in P(y > L) per level: the misclassified probability
    (estimate,) = s.acquisition_error_
    assert 0 < estimate < 0.5


def test_exceedance_acquisition_batches_are_distinct_and_deterministic():
    model = uqcore.load_model("curved-boundary")
    X = 1.0 + 0.1 * np.random.default_rng(3).standard_normal((14, 2))
    y = run_model(model, X)
    C = candidates(2, n=3000)
    picks = []
    for _ in range(2):
        s = uqcore.load_surrogate(
            "change-surface", boundary="classifier", region2_model="gp", acquisition="exceedance"
        )
        picks.append(s.suggest(X, y, C, n=3, levels=[0.5, 1.25]))
    np.testing.assert_array_equal(picks[0], picks[1])
    assert len(set(picks[0].tolist())) == 3
    assert len(s.acquisition_error_) == 2


def test_exceedance_acquisition_fits_before_the_full_coefficient_count():
    # 4 runs, two per class: too few for two quadratics, enough for a provisional fit
    model = uqcore.load_model("bending-onset")
    X = np.array([0.9, 1.0, 1.1, 1.25])[:, None]
    y = run_model(model, X)
    C = candidates(1)
    s = uqcore.load_surrogate("two-region-quadratic", region2_model="gp", acquisition="exceedance")
    (k,) = s.suggest(X, y, C, n=1, levels=[0.8, 1.35])
    assert len(s.acquisition_error_) == 2
    with pytest.raises(UQInputError, match=r"^design: "):
        s.fit(X, y)  # outside suggest the full count still holds
    assert 0 <= k < len(C)


def test_gp_region2_interval_covers_and_persists(tmp_path):
    model = uqcore.load_model("bending-onset")
    X = np.linspace(0.8, 1.3, 10)[:, None]
    y = run_model(model, X)
    C = candidates(1, n=20000)
    s = uqcore.load_surrogate("two-region-quadratic", region2_model="gp").fit(X, y)
    assert type(s.models_[1]).__name__ == "GaussianProcess"
    levels = [0.9, 1.35]
    report = s.statistic_intervals(X, y, C, levels)
    random = [RandomParameter("x1", "normal", {"mean": 1, "std": 0.1})]
    for entry, level in zip(report["exceedance"], levels):
        lo, hi = entry["interval"]
        assert lo <= model.exceedance(level, random) <= hi
        assert hi - lo < 0.2
    path = tmp_path / "s.json"
    s.save(path)
    loaded = uqcore.Surrogate.load(path)
    np.testing.assert_allclose(loaded.predict(C[:50]), s.predict(C[:50]), rtol=1e-9)


@pytest.mark.parametrize("surrogate", ["two-region-quadratic", "change-surface"])
@pytest.mark.parametrize(
    ("field", "value"), [("acquisition", "misclassification"), ("region2_model", "spline")]
)
def test_bad_acquisition_and_region2_model(surrogate, field, value):
    model = uqcore.load_model("bending-onset")
    X = np.linspace(0.8, 1.3, 10)[:, None]
    with pytest.raises(UQInputError, match=rf"^surrogate\.{field}: .*use one of"):
        uqcore.load_surrogate(surrogate, **{field: value}).fit(X, run_model(model, X))
    typo = {"acquisition": "exceedence", "region2_model": "quadratc"}[field]
    with pytest.raises(UQInputError, match=rf"^surrogate\.{field}: .*did you mean"):
        uqcore.load_surrogate(surrogate, **{field: typo}).fit(X, run_model(model, X))


def _jump_design(**params) -> tuple[np.ndarray, np.ndarray, object]:
    """The subcritical jump from 4 runs (one past the boundary x1 = 1.05 but near it) plus
    4 suggested, levels 0.5 (decided by the jump alone) and 1.25 (on the branch)."""
    model = uqcore.load_model("subcritical-onset")
    C = candidates(1)
    X = np.array([0.929, 0.959, 1.047, 1.264])[:, None]
    y = run_model(model, X)
    s = uqcore.load_surrogate(
        "two-region-quadratic", region2_model="auto", acquisition="exceedance", **params
    )
    while len(y) < 8:
        (k,) = s.suggest(X, y, C, n=1, levels=[0.5, 1.25])
        X = np.vstack([X, C[k : k + 1]])
        y = np.concatenate([y, run_model(model, C[k : k + 1])])
    return X, y, s


def _bracket_mass(X: np.ndarray, y: np.ndarray, threshold: float) -> float:
    from scipy import stats

    lo, hi = X[y <= threshold, 0].max(), X[y > threshold, 0].min()
    return float(stats.norm.cdf(hi, 1.0, 0.1) - stats.norm.cdf(lo, 1.0, 0.1))


def test_bracket_budget_bisects_a_jump_before_filling_the_regions():
    X0, y0, s0 = _jump_design()
    X1, y1, s1 = _jump_design(bracket_budget=0.01)
    s0.fit(X0, y0)
    s1.fit(X1, y1)
    # without the budget a run goes to fill region 1, which decides no exceedance, and
    # the bracket keeps 4% of the probability; with it every run below the branch's
    # level-1.25 crossing splits the bracket
    mass0 = _bracket_mass(X0, y0, s0.threshold_)
    mass1 = _bracket_mass(X1, y1, s1.threshold_)
    assert X0[4:, 0].min() < 0.9 and mass0 > 0.035
    assert X1[4:, 0].min() > 1.0 and mass1 < 0.03
    # the bracket's mass bounds the boundary's error in P(y > 0.5): exact P(x1 > 1.05)
    exact = 1.0 - 0.6914624612740131
    C = candidates(1)
    err1 = abs(np.mean(s1.predict(C) > 0.5) - exact)
    assert err1 < mass1 + 0.01  # (+ the candidates' own Monte Carlo error)


def test_bracket_budget_must_be_a_probability():
    s = uqcore.load_surrogate("two-region-quadratic", bracket_budget=1.5)
    with pytest.raises(UQInputError, match="bracket_budget"):
        s.check_params()
    s = uqcore.load_surrogate("change-surface", bracket_budget="x")
    with pytest.raises(UQInputError, match="bracket_budget"):
        s.check_params()
