"""Reduced-order aerodynamics (``aero = "rom"``): balanced reduction of the exact recursion.

Small lattices (4 x 4 rings, 59 states) keep the Lyapunov solves and marches fast; the
convergence tables at the studies' lattices are in ``docs/rom.md``
(``examples/validation/rom_convergence.py``).
"""

from __future__ import annotations

import hashlib
import json
import pickle

import numpy as np
import pytest
from uq_deltawing import cache, rom
from uq_deltawing.model import DeltaWingModel

from uqcore.errors import UQInputError
from uqcore.model import Model

SMALL = {"n_chordwise": 4, "n_spanwise": 4}
THETA = np.concatenate([[0.0], np.geomspace(1e-3, np.pi, 120)])


@pytest.fixture(scope="module")
def exact(isolated_cache):
    return DeltaWingModel(**SMALL)


@pytest.fixture(scope="module")
def system(exact):
    return exact.exact_aero.dense()


@pytest.fixture(scope="module")
def balanced(system):
    return rom.balance(*system)


@pytest.fixture(scope="module")
def response(system):
    return rom.frequency_response(*system, THETA)


def _hinf(G, Gr):
    return float(np.linalg.norm(G - Gr, ord=2, axis=(1, 2)).max())


def test_the_balanced_realization_has_equal_diagonal_gramians(balanced):
    P, Q = rom.gramians(balanced.A, balanced.B, balanced.C)
    scale = balanced.hsv[0]
    np.testing.assert_allclose(P, np.diag(balanced.hsv), atol=1e-6 * scale)
    np.testing.assert_allclose(Q, np.diag(balanced.hsv), atol=1e-6 * scale)
    assert np.all(np.diff(balanced.hsv) <= 0)


def test_full_order_reproduces_the_exact_recursion(exact, balanced, response):
    """All states (rom_states = the exact order) give the exact frequency response."""
    red = rom.reduce(balanced, exact.exact_order)
    assert red.n_states == balanced.order <= exact.exact_order
    got = rom.frequency_response(*red.dense(), THETA)
    scale = np.abs(response).max()
    assert _hinf(response, got) < 1e-7 * scale


@pytest.mark.parametrize("method", rom.METHODS)
def test_error_converges_and_obeys_the_hankel_bound(balanced, response, method):
    """||G - G_k||_inf <= 2 sum of the discarded Hankel singular values, and the measured
    error falls by orders of magnitude as k grows."""
    floor = 1e-8 * np.abs(response).max()  # round-off of the balancing
    errors = []
    for k in (2, 4, 8, 16, 24):
        red = rom.reduce(balanced, k, method)
        assert red.n_states == k
        assert rom.spectral_radius(red.A) < 1.0
        err = _hinf(response, rom.frequency_response(*red.dense(), THETA))
        assert err <= red.error_bound + floor, (k, err, red.error_bound)
        assert err >= 0.9 * balanced.hsv[k] - floor  # sigma_{k+1} bounds it below (grid: 0.9)
        errors.append(err)
    assert errors[-1] < 1e-3 * errors[0]
    assert all(b < a for a, b in zip(errors, errors[1:])), errors


def test_residualization_keeps_the_steady_gain(balanced, response):
    red = rom.reduce(balanced, 3, "residualize")
    dc = rom.frequency_response(*red.dense(), [0.0])[0]
    np.testing.assert_allclose(dc, response[0], atol=1e-9 * np.abs(response[0]).max())
    trunc = rom.frequency_response(*rom.reduce(balanced, 3, "truncate").dense(), [0.0])[0]
    assert np.abs(trunc - response[0]).max() > 1e3 * np.abs(dc - response[0]).max()


def test_an_unstable_system_is_refused():
    A = np.diag([0.5, 1.01])
    with pytest.raises(ValueError, match="not stable"):
        rom.balance(A, np.ones((2, 1)), np.ones((1, 2)), np.zeros((1, 1)))


def test_the_model_marches_and_flutters_with_the_reduced_aerodynamics(exact):
    """rms_tip and the linear flutter speed and frequency at k = 16 are close to exact;
    k = 2 is not (the option reaches the march and the flutter analysis)."""
    batch = {
        "thickness": np.array([0.0014, 0.0016, 0.0018]),
        "velocity": np.array([25.0, 28.0, 31.0]),
    }
    short = dict(SMALL, sim_time=0.4)
    ref = DeltaWingModel(**short).evaluate(batch)["rms_tip"]
    good = DeltaWingModel(aero="rom", rom_states=16, **short)
    poor = DeltaWingModel(aero="rom", rom_states=2, **short)
    assert good.aero.n_states == 16 and good.linear.A.shape == (16, 16)
    np.testing.assert_allclose(good.evaluate(batch)["rms_tip"], ref, rtol=2e-3)
    assert np.abs(poor.evaluate(batch)["rms_tip"] / ref - 1).max() > 1e-2
    h, E = np.array([0.0016]), np.array([3.3e9])
    uf, ff = exact.flutter_speeds(h, E)
    ur, fr = good.flutter_speeds(h, E)
    assert ur == pytest.approx(uf, rel=1e-3) and fr == pytest.approx(ff, rel=1e-3)
    assert poor.flutter_speeds(h, E)[0] != pytest.approx(uf, rel=1e-3)


def test_a_sample_alone_and_in_a_batch_gives_the_same_bits():
    model = DeltaWingModel(
        aero="rom", rom_states=12, sim_time=0.1, rms_fraction=1.0, record_history=True, **SMALL
    )
    rng = np.random.default_rng(3)
    n = 70  # two tiles
    batch = {
        "thickness": rng.normal(0.0016, 0.00008, n),
        "velocity": rng.uniform(20.0, 35.0, n),
    }
    whole = model.evaluate(batch)
    for i in (0, 37, n - 1):
        alone = model.evaluate({k: v[i : i + 1] for k, v in batch.items()})
        for name in ("rms_tip", "peak_tip"):
            assert alone[name][0].tobytes() == whole[name][i].tobytes()
        a, w = alone["q_history"][0], whole["q_history"][i]
        assert a.tobytes() == w[: a.shape[0]].tobytes()


def test_the_balancing_is_cached_on_disk_and_the_model_pickles(isolated_cache):
    model = DeltaWingModel(aero="rom", rom_states=10, **SMALL)
    A = model.aero.A
    files = list(cache.cache_dir().glob("*.npz"))
    cache.clear_memory()
    again = pickle.loads(pickle.dumps(model))
    assert again.aero_kind == "rom" and again.rom_states == 10
    assert again.aero.A.tobytes() == A.tobytes()
    assert sorted(cache.cache_dir().glob("*.npz")) == sorted(files)  # nothing recomputed


def test_options_round_trip_and_the_exact_key_is_unchanged():
    exact = DeltaWingModel(**SMALL)
    assert exact.get_options()["aero"] == "exact" and exact.get_options()["rom_states"] is None
    # the key of the exact model is the one it had before the aero options (and
    # time_scheme, omega_dt_max and substep_load at their defaults) existed, but for its
    # numerics revision
    new_options = ("aero", "rom_states", "time_scheme", "omega_dt_max", "substep_load")
    opts = {
        k: v
        for k, v in exact.get_options().items()
        if k not in (*new_options, *exact.non_result_options)
    }
    assert set(Model.result_options(exact)) - set(exact.result_options()) == set(new_options)
    payload = {"model": "uq_deltawing.model.DeltaWingModel", "options": opts}
    payload["numerics_revision"] = exact.numerics_revision  # the one deliberate change

    old = hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]
    assert exact.cache_key() == old
    rom12 = DeltaWingModel(aero="rom", rom_states=12, **SMALL)
    rebuilt = DeltaWingModel(**rom12.get_options())
    assert rebuilt.cache_key() == rom12.cache_key()
    assert rom12.cache_key() not in (
        exact.cache_key(),
        DeltaWingModel(aero="rom", **SMALL).cache_key(),
    )


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"aero": "rom", "rom_states": 0}, "options.rom_states"),
        ({"aero": "rom", "rom_states": 60}, "options.rom_states"),  # exact order 59
        ({"aero": "rom", "rom_states": "many"}, "options.rom_states"),
        ({"rom_states": 12}, "options.rom_states"),  # without aero = "rom"
        ({"aero": "fast"}, "options.aero"),
    ],
)
def test_bad_rom_options_name_the_field(options, field):
    with pytest.raises(UQInputError) as exc:
        DeltaWingModel(**SMALL, **options)
    assert exc.value.field == field
    assert "\n" not in str(exc.value)


def test_the_command_line_refuses_rom_states_with_exit_code_2(capsys):
    from uqcore.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["describe", "delta-wing", "--option", "aero=rom", "--option", "rom_states=0"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "options.rom_states" in err and len(err.splitlines()) == 1


def test_a_lattice_with_an_unstable_recursion_has_no_reduced_model(isolated_cache, monkeypatch):
    monkeypatch.setattr(rom, "spectral_radius", lambda A: 1.5)  # no real lattice is unstable
    model = DeltaWingModel(aero="rom", n_chordwise=3, n_spanwise=3)
    with pytest.raises(UQInputError) as exc:
        model.aero  # noqa: B018
    assert exc.value.field == "options.aero" and "not stable" in str(exc.value)
