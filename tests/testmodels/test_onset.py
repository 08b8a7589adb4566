"""The analytic bifurcation models: exact P(y > L) and mean against a large Monte Carlo."""

import numpy as np
import pytest

import uqcore
from uqcore.errors import UQInputError
from uqcore.params import RandomParameter

MODELS = ("subcritical-onset", "supercritical-onset", "curved-boundary", "boundary-4d")


def _normal_inputs(model, mean=1.0, std=0.1):
    return [RandomParameter(n, "normal", {"mean": mean, "std": std}) for n in model.input_names()]


def _sample(model, n, seed, mean=1.0, std=0.1):
    X = mean + std * np.random.default_rng(seed).standard_normal((n, model.dim))
    return X, model.evaluate({f"x{i + 1}": X[:, i] for i in range(model.dim)})["y"]


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize(("mean", "std"), [(1.0, 0.1), (1.02, 0.07)])
def test_exact_statistics_match_monte_carlo(name, mean, std):
    model = uqcore.load_model(name)
    random = _normal_inputs(model, mean, std)
    n = 200_000
    _, y = _sample(model, n, seed=10 * MODELS.index(name) + int(100 * mean), mean=mean, std=std)
    for level in (0.005, 0.5, 1.0, 1.25):
        p = model.exceedance(level, random)
        tol = 4.5 * np.sqrt(max(p * (1 - p), 1e-4) / n)
        assert abs(np.mean(y > level) - p) < tol, (level, p)
    assert abs(y.mean() - model.mean(random)) < 4.5 * y.std() / np.sqrt(n)


def test_margin_and_boundary():
    sub, sup = uqcore.load_model("subcritical-onset"), uqcore.load_model("supercritical-onset")
    x = np.array([[1.05 - 1e-9], [1.05 + 1e-9]])
    assert sub.margin(x) == pytest.approx([0, 0], abs=1e-7)
    ys = sub.evaluate({"x1": x[:, 0]})["y"]
    assert ys[0] < 0.01 and ys[1] == pytest.approx(1.0)  # a jump of the height
    yp = sup.evaluate({"x1": x[:, 0]})["y"]
    assert yp[0] == 0 and yp[1] < 1e-3  # continuous, a kink
    # the curved boundary: m = 0 on a parabola in x1
    curved = uqcore.load_model("curved-boundary")
    z1 = np.linspace(-0.2, 0.2, 5)
    x2 = 1 + (1 - 5 * z1 - 100 * z1**2) / 10
    np.testing.assert_allclose(curved.margin(np.column_stack([1 + z1, x2])), 0, atol=1e-12)


@pytest.mark.parametrize(("mean", "std"), [(1.0, 0.1), (1.02, 0.07)])
def test_saturating_onset_exact_statistics(mean, std):
    model = uqcore.load_model("supercritical-onset", onset="saturating")
    random = _normal_inputs(model, mean, std)
    n = 200_000
    _, y = _sample(model, n, seed=7 + int(100 * mean), mean=mean, std=std)
    assert y.max() < model.height  # the branch levels off below h
    for level in (0.005, 0.5, 0.8, 0.95):
        p = model.exceedance(level, random)
        tol = 4.5 * np.sqrt(max(p * (1 - p), 1e-4) / n)
        assert abs(np.mean(y > level) - p) < tol, (level, p)
    assert model.exceedance(1.0, random) == 0.0
    assert abs(y.mean() - model.mean(random)) < 4.5 * y.std() / np.sqrt(n)
    for level in (0.003, 0.2, 0.9):
        m = model.margin_at(level)
        assert model.response(m + 1e-9) > level >= model.response(m - 1e-9)


def test_level_inverse():
    for name in MODELS:
        model = uqcore.load_model(name)
        for level in (0.003, 0.2, 0.9, 1.5):
            m = model.margin_at(level)
            assert model.response(m + 1e-9) > level >= model.response(m - 1e-9)


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"onset": "hopf"}, "onset"),
        ({"weights": [1.0, 2.0]}, "weights"),
        ({"weights": [0.0]}, "weights"),
        ({"curvature": "x"}, "curvature"),
        ({"height": -1.0}, "height"),
    ],
)
def test_bad_options(options, field):
    with pytest.raises(UQInputError, match=rf"^model\.subcritical-onset\.{field}: "):
        uqcore.load_model("subcritical-onset", **options)


def test_exact_statistics_need_normal_inputs():
    model = uqcore.load_model("curved-boundary")
    with pytest.raises(UQInputError, match="^random: "):
        model.exceedance(0.5, [RandomParameter("x1", "uniform", {"lower": 0, "upper": 2})])


def test_a_boundary_beyond_the_tails_leaves_the_statistics_finite():
    # the jump's boundary 60 standard deviations below the mean: every input is past it,
    # so y = 1 + m / 2 with m = 10 (x1 - 1) + 60 and E[y] = 31 exactly
    model = uqcore.load_model("subcritical-onset", offset=-60.0)
    random = _normal_inputs(model)
    assert model.mean(random) == pytest.approx(31.0, rel=1e-12)
    assert model.exceedance(0.5, random) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize(("mean", "std"), [(1.0, 0.1), (1.02, 0.07)])
def test_bending_onset_exact_statistics(mean, std):
    model = uqcore.load_model("bending-onset")
    random = _normal_inputs(model, mean, std)
    n = 200_000
    _, y = _sample(model, n, seed=3 + int(100 * mean), mean=mean, std=std)
    # the branch levels off, then climbs again: its slope has a minimum between two maxima
    x = np.linspace(1.06, 1.15, 91)  # from past the onset to the bend (x1 = 1.15)
    slope = np.gradient(model.evaluate({"x1": x})["y"], x)
    assert slope.min() < 0.5 * slope[0] and slope.min() < 0.5 * slope[-1]
    for level in (0.005, 0.5, 0.9, 1.2, 1.5):
        p = model.exceedance(level, random)
        tol = 4.5 * np.sqrt(max(p * (1 - p), 1e-4) / n)
        assert abs(np.mean(y > level) - p) < tol, (level, p)
    assert model.exceedance(2.0, random) == 0.0
    assert abs(y.mean() - model.mean(random)) < 4.5 * y.std() / np.sqrt(n)
    for level in (0.003, 0.2, 0.9, 1.3):
        m = model.margin_at(level)
        assert model.response(m + 1e-9) > level >= model.response(m - 1e-9)


@pytest.mark.parametrize("d", [1, 2])
def test_bend_family_exact_probability_matches_monte_carlo(d):
    from uq_testmodels.bend import case_model, draw_case, normal_inputs

    rng = np.random.default_rng(99)
    n = 200_000
    for j in range(2):
        case = draw_case(rng, d)
        model = case_model(d, case["params"])
        X = 1 + case["sigma"] * np.random.default_rng(j).standard_normal((n, d))
        y = model.evaluate({f"x{i + 1}": X[:, i] for i in range(d)})["y"]
        assert np.mean(model.margin(X) > 0) == pytest.approx(case["p2"], abs=0.01)
        for level in case["levels"]:
            p = model.exceedance(level, normal_inputs(d, case["sigma"]))
            assert 0.02 < p < case["p2"]
            assert abs(np.mean(y > level) - p) < 4.5 * np.sqrt(p * (1 - p) / n), (j, level)


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"bend_at": 0.0}, "bend_at"),
        ({"bend_width": -1.0}, "bend_width"),
        ({"bend_height": -0.1}, "bend_height"),
    ],
)
def test_bad_bend_options(options, field):
    with pytest.raises(UQInputError, match=rf"^model\.bending-onset\.{field}: "):
        uqcore.load_model("bending-onset", **options)
