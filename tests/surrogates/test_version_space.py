"""The version-space committee of the classifier change surface (``committee``)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import stats
from scipy.stats import qmc
from uq_surrogates.change_surface import ChangeSurface
from uq_surrogates.version_space import augment, hit_and_run, sample_version_space

import uqcore
from uqcore.errors import UQInputError

OPTIONS = {"boundary": "classifier", "boundary_estimate": "midpoint"}


def curved_design(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    model = uqcore.load_model("curved-boundary")
    X = 1.0 + 0.1 * stats.norm.ppf(qmc.LatinHypercube(d=2, seed=seed).random(n))
    return X, model.evaluate({"x1": X[:, 0], "x2": X[:, 1]})["y"]


def test_hit_and_run_samples_satisfy_every_constraint_and_are_uniform():
    # the positive octant of the sphere: every sample inside, coordinates' mean 1/2
    S = hit_and_run(np.eye(3), np.full(3, 0.3), n_samples=4000)
    assert S.shape == (4000, 3)
    np.testing.assert_allclose(np.linalg.norm(S, axis=1), 1.0, rtol=1e-12)
    assert (S >= 0).all()
    np.testing.assert_allclose(S.mean(axis=0), 0.5, atol=0.03)
    # a thin cone from training labels: every label respected by every sample
    X, y = curved_design(12, 3)
    F = np.column_stack([X, X**2, X[:, 0] * X[:, 1]])
    F = (F - F.mean(axis=0)) / F.std(axis=0)
    region2 = y > 0.05 * y.max()
    vs = sample_version_space(F, region2)
    assert vs.separable and vs.margin > 0
    s = np.where(region2, 1.0, -1.0)
    assert (s[:, None] * (augment(F) @ vs.samples.T) > 0).all()
    assert (s * (augment(F) @ vs.centroid()) > 0).all()  # the Bayes point fits every label


def test_bayes_point_misclassifies_less_than_the_max_margin_classifier():
    # a degree-2 boundary from 15 LHS runs: the version space's centroid leaves less of
    # the probability on the wrong side than the nearly hard-margin logistic boundary
    X_mc = 1.0 + 0.1 * np.random.default_rng(5).standard_normal((20_000, 2))
    model = uqcore.load_model("curved-boundary")
    y_mc = model.evaluate({"x1": X_mc[:, 0], "x2": X_mc[:, 1]})["y"]
    wrong = {"bootstrap": [], "version-space": []}
    for seed in range(12):
        X, y = curved_design(15, seed)
        for committee, errors in wrong.items():
            s = ChangeSurface(**OPTIONS, committee=committee).fit(X, y)
            errors.append(np.mean((s.region_of(X_mc) == 2) != (y_mc > s.threshold_)))
    assert np.mean(wrong["version-space"]) < 0.9 * np.mean(wrong["bootstrap"])


def test_non_separable_classes_fall_back_with_the_reason():
    g = np.linspace(-1.0, 1.0, 4)
    X = np.array([[a, b] for a in g for b in g])
    y = (X[:, 0] * X[:, 1] > 0).astype(float)  # XOR: no straight boundary
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = ChangeSurface(**OPTIONS, classifier_degree=1, committee="version-space").fit(X, y)
        assert s.committee_used_ == "bootstrap"
        assert "not separable" in s.committee_reason_
        # degree 2 (the x1 x2 feature) separates it: the version space is used
        s2 = ChangeSurface(**OPTIONS, committee="version-space").fit(X, y)
    assert s2.committee_used_ == "version-space" and s2.committee_reason_ == ""
    assert s2.n_misclassified_ == 0


def test_version_space_suggests_a_disputed_candidate_and_round_trips(tmp_path):
    X, y = curved_design(15, 1)
    C = 1.0 + 0.1 * np.random.default_rng(7).standard_normal((4000, 2))
    s = uqcore.load_surrogate("change-surface", **OPTIONS, committee="version-space")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pick = s.suggest(X, y, C, 2)
    q = s._region2_probability(X, y, C[pick], s._signed_score(C[pick]), s._gap(X, y))
    assert ((q > 0.05) & (q < 0.95)).all()
    assert s.boundary_info()["committee"] == "version-space"
    s.save(tmp_path / "vs.json")
    loaded = uqcore.Surrogate.load(tmp_path / "vs.json")
    np.testing.assert_array_equal(loaded.predict(C), s.predict(C))
    a = s.statistic_intervals(X, y, C, [0.5])["exceedance"][0]
    b = loaded.statistic_intervals(X, y, C, [0.5])["exceedance"][0]
    assert a["interval"] == b["interval"]


def test_committee_option_is_checked():
    X, y = curved_design(15, 0)
    with pytest.raises(UQInputError, match="surrogate.committee"):
        ChangeSurface(**OPTIONS, committee="jury").fit(X, y)
    with pytest.raises(UQInputError, match="classifier"):
        ChangeSurface(committee="version-space").fit(X, y)


@pytest.mark.parametrize("seed", [5, 7])
def test_fill_below_one_fills_a_short_region_2_first(seed):
    # 10 LHS runs, 4 of them in region 2 (a quadratic needs 6): with the default rule the
    # disputed mass (> 10%) sends the run to the boundary, in region 1 here; with
    # fill_below = 1 the short region is filled first
    X, y = curved_design(10, seed)
    C = 1.0 + 0.1 * np.random.default_rng(7).standard_normal((4000, 2))
    regions = []
    for fill_below in (0.1, 1.0):
        s = ChangeSurface(
            **OPTIONS,
            region2_model="auto",
            acquisition="exceedance",
            committee="version-space",
            fill_below=fill_below,
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            pick = s.suggest(X, y, C, 1, levels=(0.5, 1.25))
        assert int((y > s.threshold_).sum()) == 4
        regions.append(int(s.region_of(C[pick])[0]))
    assert regions == [1, 2]
    with pytest.raises(UQInputError, match="surrogate.fill_below"):
        ChangeSurface(**OPTIONS, fill_below=2.0).check_params()
