import numpy as np
import pytest
from scipy import stats
from uq_testmodels.hopf import finite_time_rms, integrate_hopf, limit_cycle_radius

import uqcore
from uqcore.errors import UQInputError


def test_rms_of_the_limit_cycle_is_sqrt_mu_over_2():
    # x = sqrt(mu) cos(omega t) on the cycle, and mean(cos^2) = 1/2 over whole periods
    mu = np.array([0.5, 1.0, 2.0, 4.0])
    rms = integrate_hopf(mu, omega=2 * np.pi * 5, r0=0.05, t_end=20.0, n_steps=4000)
    np.testing.assert_allclose(rms, np.sqrt(mu / 2), rtol=1e-4)
    # the square-root law: log-log slope 1/2
    slope = np.polyfit(np.log(mu), np.log(rms), 1)[0]
    assert slope == pytest.approx(0.5, abs=1e-3)


def test_zero_below_onset_and_square_root_above_through_the_model():
    m = uqcore.load_model("hopf")
    v = np.array([20.0, 23.0, 25.0, 27.0, 29.0, 31.0])
    out = m.evaluate({"velocity": v})
    mu = m.mu({"velocity": v})
    np.testing.assert_allclose(mu, 10.0 * (v / 26.0 - 1.0))
    below = mu < 0
    assert np.all(out["rms_tip"][below] < 1e-4)
    np.testing.assert_allclose(out["rms_tip"][~below], np.sqrt(mu[~below] / 2), rtol=1e-3)
    np.testing.assert_allclose(m.analytic_rms({"velocity": v})[~below], np.sqrt(mu[~below] / 2))
    assert np.all(m.analytic_rms({"velocity": v})[below] == 0)


def test_onset_moves_with_thickness_and_modulus_as_sqrt_e_h3():
    m = uqcore.load_model("hopf")
    h = np.array([0.0014, 0.0016, 0.0018])
    E = np.array([3.0e9, 3.3e9, 3.6e9])
    uc = m.critical_velocity({"thickness": h, "youngs_modulus": E})
    np.testing.assert_allclose(uc, 26.0 * np.sqrt(E / 3.3e9 * (h / 0.0016) ** 3))
    # at 27 m/s the change point in thickness is h_c = h_ref (27/26)^(2/3)
    h_c = 0.0016 * (27 / 26) ** (2 / 3)
    rms = m.evaluate({"thickness": [0.97 * h_c, 1.03 * h_c]})["rms_tip"]
    assert rms[0] > 0.2 and rms[1] < 1e-3


def test_exceedance_probability_matches_the_closed_form():
    # End to end: Box-Muller thickness (the paper's N(0.0016, 0.00008)), time-marched model,
    # P(rms > 0.5) = P(mu > 0.5) = P(h < h_ref (U / (1.05 U_c))^(2/3)) at U = 27 m/s.
    p = uqcore.RandomParameter("thickness", "normal", {"mean": 0.0016, "std": 0.00008})
    h = uqcore.load_sampler("boxmuller").sample([p], 4000, seed=0)[:, 0]
    rms = uqcore.load_model("hopf").evaluate({"thickness": h, "velocity": [27.0]})["rms_tip"]
    h_c = 0.0016 * (27.0 / (1.05 * 26.0)) ** (2 / 3)
    exact = stats.norm.cdf((h_c - 0.0016) / 0.00008)
    estimate = np.mean(rms > 0.5)
    assert abs(estimate - exact) < 4 * np.sqrt(exact * (1 - exact) / len(h))


def test_subcritical_variant_has_hysteresis():
    # mu in (-1/4, 0): both the rest state and the cycle r*^2 = (1 + sqrt(1 + 4 mu)) / 2 are
    # stable; which one is reached depends on the start.
    mu = np.array([-0.5, -0.1, 0.2])
    omega, t_end, steps = 2 * np.pi * 5, 20.0, 4000
    small = integrate_hopf(mu, omega, 0.05, t_end, steps, "subcritical")
    large = integrate_hopf(mu, omega, 1.0, t_end, steps, "subcritical")
    stable = np.sqrt(0.5 * (1 + np.sqrt(1 + 4 * mu[1:]))) / np.sqrt(2)
    # from a small start it decays to rest: below the envelope r0 exp(mu t) at the window start
    # (rms = r / sqrt(2) more than covers the slowing by the cubic term, ~ r0^2 / |mu|)
    envelope = 0.05 * np.exp(mu[:2] * 0.75 * t_end)
    assert np.all(small[:2] < envelope) and np.all(small[:2] < 0.01)
    assert small[2] == pytest.approx(stable[1], rel=1e-4)
    assert large[0] < 1e-3  # below the fold mu = -1/4 only rest remains (well below: no ghost)
    np.testing.assert_allclose(large[1:], stable, rtol=1e-4)
    np.testing.assert_allclose(
        limit_cycle_radius(mu, "subcritical", 0.05) / np.sqrt(2), [0, 0, stable[1]]
    )
    np.testing.assert_allclose(limit_cycle_radius(mu, "subcritical", 1.0)[1:] / np.sqrt(2), stable)
    m = uqcore.load_model("hopf", variant="subcritical", r0=1.0)
    v = 26.0 * (1 - 0.01)  # mu = -0.1
    assert m.evaluate({"velocity": [v]})["rms_tip"][0] == pytest.approx(stable[0], rel=1e-3)


def test_divergence_is_a_recorded_failure_not_a_number():
    # a very thin plate: mu ~ 1e5 makes the explicit march unstable
    out = uqcore.load_model("hopf", t_end=1.0).evaluate({"thickness": [1e-6, 0.0016]})
    assert set(out.failures) == {0}
    assert np.isnan(out["rms_tip"][0]) and np.isfinite(out["rms_tip"][1])


def test_bad_options():
    with pytest.raises(
        UQInputError, match=r"^model\.hopf\.variant: .*supercritical or subcritical"
    ):
        uqcore.load_model("hopf", variant="transcritical")
    with pytest.raises(UQInputError, match=r"^model\.hopf\.dt: must be positive"):
        uqcore.load_model("hopf", dt=0.0)
    with pytest.raises(UQInputError, match=r"^model\.hopf\.dt: "):
        uqcore.load_model("hopf", dt=10.0)


def test_analytic_exceedance_two_random_inputs_against_the_time_march():
    m = uqcore.load_model("hopf", dt=0.01)  # rms within 1e-3 of its limit for mu >= 0.5
    h = uqcore.RandomParameter("thickness", "normal", {"mean": 0.0016, "std": 0.00008})
    E = uqcore.RandomParameter("youngs_modulus", "normal", {"mean": 3.3e9, "std": 3.3e8})
    # one random input: the closed form of test_exceedance_probability_matches_the_closed_form
    h_c = 0.0016 * (27.0 / (1.05 * 26.0)) ** (2 / 3)
    one = m.analytic_exceedance(0.5, [h], {"velocity": 27.0})
    assert one == pytest.approx(stats.norm.cdf((h_c - 0.0016) / 0.00008), rel=1e-12)
    n = 4000
    x = uqcore.load_sampler("random").sample([h, E], n, seed=8)
    v = np.repeat([25.0, 29.0], n)
    rms = m.evaluate(
        {"thickness": np.tile(x[:, 0], 2), "youngs_modulus": np.tile(x[:, 1], 2), "velocity": v}
    )["rms_tip"]
    for i, speed in enumerate((25.0, 29.0)):
        exact = m.analytic_exceedance(0.5, [h, E], {"velocity": speed})
        estimate = np.mean(rms[i * n : (i + 1) * n] > 0.5)
        assert abs(estimate - exact) < 4 * np.sqrt(exact * (1 - exact) / n)
    assert m.analytic_exceedance(0.5, [], {"velocity": 31.0}) == 1.0
    assert m.analytic_exceedance(0.5, [], {"velocity": 23.0}) == 0.0
    with pytest.raises(UQInputError, match=r"^random\.velocity: no closed form"):
        m.analytic_exceedance(
            0.5, [uqcore.RandomParameter("velocity", "uniform", {"lower": 20.0, "upper": 30.0})]
        )


def test_finite_time_closed_form_matches_the_march_across_onset():
    # r^2(t) = mu / (1 + (mu / r0^2 - 1) exp(-2 mu t)) averaged over the window, including
    # the slow growth near onset that the long-time limit misses
    mu = np.array([-1.0, -0.3, -0.05, 0.0, 0.02, 0.05, 0.1, 0.2, 0.5, 2.0])
    marched = integrate_hopf(mu, 2 * np.pi * 5, 0.05, 20.0, 4000)
    closed = finite_time_rms(mu, 0.05, 20.0)
    np.testing.assert_allclose(marched, closed, rtol=5e-3)
    limit = limit_cycle_radius(mu) / np.sqrt(2)
    assert abs(closed[4] / limit[4] - 1) > 0.4  # mu = 0.02: far from its limit after 20 s
    m = uqcore.load_model("hopf")
    v = np.array([25.5, 26.0, 26.5])
    np.testing.assert_allclose(
        m.evaluate({"velocity": v})["rms_tip"], m.finite_time_rms({"velocity": v}), rtol=5e-3
    )


def test_finite_horizon_exceedance_matches_the_full_monte_carlo_at_low_levels():
    # levels 0.1 and 0.3 have thresholds mu_L the 20 s march does not converge to; the
    # finite-horizon closed form accounts for it, the long-time limit does not
    m = uqcore.load_model("hopf")
    h = uqcore.RandomParameter("thickness", "normal", {"mean": 0.0016, "std": 0.00008})
    # 4096 Sobol' points stratify the single input into 4096 equiprobable cells, so the
    # fraction of points below a thickness threshold is within ~1/n of the probability
    n = 4096
    x = uqcore.load_sampler("sobol").sample([h], n, seed=5)[:, 0]
    rms = m.evaluate({"thickness": x, "velocity": [27.0]})["rms_tip"]
    for level in (0.1, 0.3):
        exact = m.analytic_exceedance(level, [h], {"velocity": 27.0}, horizon="finite")
        limit = m.analytic_exceedance(level, [h], {"velocity": 27.0})
        assert abs(np.mean(rms > level) - exact) < 3 / n
        assert abs(limit - exact) > 20 / n
    with pytest.raises(UQInputError, match=r"^fixed\.velocty: not an input"):
        m.analytic_exceedance(0.5, [h], {"velocty": 27.0})
    with pytest.raises(UQInputError, match=r"^horizon: "):
        m.onset_mu(0.1, horizon="forever")
    with pytest.raises(UQInputError, match=r"^model\.hopf\.variant: no finite-time"):
        uqcore.load_model("hopf", variant="subcritical").finite_time_rms({})


# -- marching to saturation (t_end = "saturate") -----------------------------------------
NEAR_ONSET = 26.0 * np.array([1.01, 1.02])  # mu = 0.1, 0.2: growth still slow at 20 s


def test_saturation_recovers_the_exact_amplitude_near_onset_where_a_fixed_run_is_wrong():
    v = {"velocity": NEAR_ONSET}
    exact = uqcore.load_model("hopf").analytic_rms(v)
    fixed = uqcore.load_model("hopf").evaluate(v)["rms_tip"]  # the default fixed 20 s
    fixed_err = np.abs(fixed / exact - 1)
    assert np.all(fixed_err > 0.03)  # 32% and 3.9% low: not yet saturated
    out = uqcore.load_model("hopf", t_end="saturate").evaluate(v)
    assert not out.failures
    np.testing.assert_array_equal(out["settled"], [1.0, 1.0])
    err = np.abs(out["rms_tip"] / exact - 1)
    assert np.all(err < 0.01), err
    assert np.all(err < fixed_err / 5)
    # settled later the nearer the onset (the approach rate is 2 mu), well before the cap
    assert 20.0 < out["settle_time"][1] < out["settle_time"][0] < 200.0


def test_a_tighter_saturation_tolerance_is_closer_to_the_exact_amplitude():
    v = {"velocity": NEAR_ONSET[:1]}
    exact = uqcore.load_model("hopf").analytic_rms(v)[0]
    err = [
        abs(uqcore.load_model("hopf", t_end="saturate", saturation_tol=tol).evaluate(v)
            ["rms_tip"][0] / exact - 1)
        for tol in (1e-2, 1e-3, 1e-4)
    ]  # fmt: skip
    assert err[0] > err[1] > err[2]
    assert err[2] < 1e-3


def test_saturation_below_onset_decays_to_the_floor_and_the_cap_keeps_the_fixed_run():
    m = uqcore.load_model("hopf", t_end="saturate", max_sim_time=20.0)
    v = np.array([23.0, 26.0 * 1.002])  # decays; grows far too slowly to settle in 20 s
    out = m.evaluate({"velocity": v})
    np.testing.assert_array_equal(out["settled"], [1.0, 0.0])
    assert out["rms_tip"][0] < 1e-3  # from 0.035 at the start; the last cycle below 1e-4
    assert out["settle_time"][0] < 20.0 and out["settle_time"][1] == pytest.approx(20.0)
    # a sample that reaches the cap has the outputs of a fixed run that long
    fixed = uqcore.load_model("hopf", t_end=20.0).evaluate({"velocity": v[1:]})["rms_tip"]
    assert out["rms_tip"][1] == fixed[0]


def test_saturation_is_batch_invariant():
    m = uqcore.load_model("hopf", t_end="saturate", max_sim_time=4.0, saturation_tol=1e-2)
    rng = np.random.default_rng(15)
    v = {"velocity": rng.uniform(20.0, 40.0, 64), "thickness": rng.normal(0.0016, 1e-4, 64)}
    whole = m.evaluate(v)
    assert 0 < whole["settled"].sum() < 64  # some settle, some decay or reach the cap
    for size, starts in ((7, range(0, 64, 7)), (1, range(0, 64, 4))):  # alone: every 4th
        parts = [m.evaluate({k: a[lo : lo + size] for k, a in v.items()}) for lo in starts]
        rows = np.concatenate([np.arange(lo, min(lo + size, 64)) for lo in starts])
        for name in ("rms_tip", "settled", "settle_time"):
            got = np.concatenate([p[name] for p in parts])
            np.testing.assert_array_equal(got, whole[name][rows], err_msg=f"{name}, {size}")


def test_the_fixed_run_has_no_saturation_outputs():
    out = uqcore.load_model("hopf").evaluate({"velocity": [27.0]})
    assert "settled" not in out and "settle_time" not in out


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"saturation_tol": 0.0}, "saturation_tol"),
        ({"saturation_tol": -1e-3}, "saturation_tol"),
        ({"max_sim_time": 0.0}, "max_sim_time"),
        ({"max_sim_time": -5.0}, "max_sim_time"),
        ({"max_sim_time": 0.1}, "max_sim_time"),  # below one period (0.2 s at 5 Hz)
        ({"max_sim_time": 1.0}, "max_sim_time"),  # fewer than saturation_cycles + 1 periods
        ({"saturation_cycles": 0}, "saturation_cycles"),
        ({"saturation_floor": 0.0}, "saturation_floor"),
        ({"max_sim_time": 1e9}, "max_sim_time"),  # past max_steps
    ],
)
def test_bad_saturation_options_are_one_line_errors(options, field):
    with pytest.raises(UQInputError) as err:
        uqcore.load_model("hopf", t_end="saturate", **options)
    assert err.value.field == f"model.hopf.{field}"
    assert "\n" not in str(err.value)


def test_t_end_is_seconds_or_saturate():
    with pytest.raises(UQInputError, match="saturate") as err:
        uqcore.load_model("hopf", t_end="saturated")
    assert err.value.field == "model.hopf.t_end"
    with pytest.raises(UQInputError, match="model.hopf.t_end"):
        uqcore.load_model("hopf", t_end="saturate").finite_time_rms({"velocity": [27.0]})


@pytest.mark.parametrize(
    "option", ["saturation_tol=0", "max_sim_time=-1", "max_sim_time=0.5", "t_end=saturated"]
)
def test_bad_saturation_options_exit_2_with_one_line_from_the_cli(option, capsys):
    from uqcore.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["eval", "hopf", "--option", "t_end=saturate", "--option", option])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: model.hopf.") and "\n" not in err
