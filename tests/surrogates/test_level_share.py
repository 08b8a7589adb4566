"""The level share of the two-region surrogates' ``suggest`` (``level_share``)."""

import warnings

import numpy as np
import pytest
from design_helpers import candidates, run_model
from sklearn.base import clone
from uq_surrogates.regions import level_share_count

import uqcore
from uqcore.errors import UQInputError
from uqcore.surrogate import Surrogate


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


# the bending onset (boundary at x1 = 1.05) with a wide bracket around its boundary: the
# boundary's doubt wins both acquisitions' comparisons
X_WIDE = np.array([0.75, 0.8, 0.85, 0.9, 1.2, 1.25, 1.3, 1.35])[:, None]
LEVEL = 1.35  # crossed on the bend's second rise, inside region 2


def test_level_share_counts_every_third_run():
    assert [level_share_count(r, 1, 1 / 3) for r in range(9)] == [0, 0, 1, 0, 0, 1, 0, 0, 1]
    assert level_share_count(6, 9, 1 / 3) == 3
    assert level_share_count(6, 9, 0.0) == 0
    assert level_share_count(6, 9, 1.0) == 9


@pytest.mark.parametrize("acquisition", ["boundary", "exceedance"])
@pytest.mark.parametrize("region2_model", ["auto", "gp"])
def test_level_share_sends_a_run_to_region_2_where_the_boundary_takes_it_without(
    acquisition, region2_model
):
    model = uqcore.load_model("bending-onset")
    y = run_model(model, X_WIDE)
    C = candidates(1)
    params = {"region2_model": region2_model, "acquisition": acquisition}
    off = uqcore.load_surrogate("two-region-quadratic", **params)
    (k_off,) = off.suggest(X_WIDE, y, C, n=1, levels=[LEVEL])
    assert off.suggest_rule_ == "bisect"
    assert 0.9 < C[k_off, 0] < 1.2  # inside the bracket
    on = uqcore.load_surrogate("two-region-quadratic", level_share=1.0, **params)
    (k_on,) = on.suggest(X_WIDE, y, C, n=1, levels=[LEVEL])
    assert on.suggest_rule_ == "level share"
    assert on.region_of(C[k_on : k_on + 1])[0] == 2
    assert abs(on.predict(C[k_on : k_on + 1])[0] - LEVEL) < 0.25  # near the fit's contour
    # with the option at 0, the default's choice exactly
    same = uqcore.load_surrogate("two-region-quadratic", level_share=0.0, **params)
    assert same.suggest(X_WIDE, y, C, n=1, levels=[LEVEL])[0] == k_off


@pytest.mark.parametrize("acquisition", ["boundary", "exceedance"])
def test_level_share_from_bisection_takes_only_the_boundarys_runs(acquisition):
    model = uqcore.load_model("bending-onset")
    C = candidates(1)
    params = {"region2_model": "auto", "acquisition": acquisition, "level_share": 1.0}
    # the wide bracket: the rules bisect, so the share takes the run
    y = run_model(model, X_WIDE)
    s = uqcore.load_surrogate("two-region-quadratic", level_share_from="bisection", **params)
    (k,) = s.suggest(X_WIDE, y, C, n=1, levels=[LEVEL])
    assert s.suggest_rule_ == "level share"
    assert s.region_of(C[k : k + 1])[0] == 2
    # a narrow bracket: the rules place the run at the level themselves, and keep it
    X = np.array([0.8, 0.9, 0.97, 1.13, 1.2, 1.3])[:, None]
    y = run_model(model, X)
    off = uqcore.load_surrogate(
        "two-region-quadratic", region2_model="auto", acquisition=acquisition
    )
    (k_off,) = off.suggest(X, y, C, n=1, levels=[LEVEL])
    assert off.suggest_rule_ not in ("bisect", "bracket")
    s = uqcore.load_surrogate("two-region-quadratic", level_share_from="bisection", **params)
    assert s.suggest(X, y, C, n=1, levels=[LEVEL])[0] == k_off
    assert s.suggest_rule_ == off.suggest_rule_


def test_level_share_batches_are_distinct_and_deterministic():
    model = uqcore.load_model("curved-boundary")
    X = 1.0 + 0.1 * np.random.default_rng(3).standard_normal((14, 2))
    y = run_model(model, X)
    C = candidates(2, n=3000)
    params = dict(boundary="classifier", region2_model="auto", acquisition="exceedance")
    picks = []
    for _ in range(2):
        s = uqcore.load_surrogate("change-surface", level_share=0.5, **params)
        picks.append(s.suggest(X, y, C, n=4, levels=[0.5, 1.25]))
    np.testing.assert_array_equal(picks[0], picks[1])
    assert len(set(picks[0].tolist())) == 4
    assert s.suggest_rule_.startswith("level share + ")  # 2 of the 4 runs (runs 15, 17)
    assert (s.region_of(C[picks[0][:2]]) == 2).all()


@pytest.mark.parametrize("surrogate", ["two-region-quadratic", "change-surface"])
def test_level_share_is_cloned_and_serialized(surrogate, tmp_path):
    s = uqcore.load_surrogate(surrogate, level_share=0.25, level_share_from="bisection")
    assert clone(s).level_share == 0.25
    assert clone(s).level_share_from == "bisection"
    model = uqcore.load_model("bending-onset")
    s.fit(X_WIDE, run_model(model, X_WIDE))
    s.save(tmp_path / "s.json")
    back = Surrogate.load(tmp_path / "s.json")
    assert (back.level_share, back.level_share_from) == (0.25, "bisection")
    np.testing.assert_array_equal(back.predict(X_WIDE), s.predict(X_WIDE))


@pytest.mark.parametrize("surrogate", ["two-region-quadratic", "change-surface"])
@pytest.mark.parametrize("bad", [-0.1, 1.5, "a third", True, None])
def test_bad_level_share(surrogate, bad):
    s = uqcore.load_surrogate(surrogate, level_share=bad)
    with pytest.raises(UQInputError, match="^surrogate.level_share: "):
        s.fit(X_WIDE, run_model(uqcore.load_model("bending-onset"), X_WIDE))


@pytest.mark.parametrize("surrogate", ["two-region-quadratic", "change-surface"])
def test_bad_level_share_from(surrogate):
    s = uqcore.load_surrogate(surrogate, level_share_from="fills")
    with pytest.raises(UQInputError, match="^surrogate.level_share_from: "):
        s.fit(X_WIDE, run_model(uqcore.load_model("bending-onset"), X_WIDE))
