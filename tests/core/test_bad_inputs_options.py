"""The option helpers of ``uqcore.options`` and what good input still does."""

from __future__ import annotations

import math

import numpy as np
import pytest

import uqcore
from uqcore.errors import UQInputError
from uqcore.options import as_bool, as_choice, as_float, as_int, as_optional, check_steps
from uqcore.study.config import parse_numbers


def test_ints_are_ints_but_whole_floats_are_accepted():
    assert as_int(2.0, "n") == 2 and type(as_int(2.0, "n")) is int
    assert as_int(np.int64(3), "n") == 3
    for bad in (2.7, "2", True, None, math.nan, math.inf, [2]):
        with pytest.raises(UQInputError, match=r"^n: must be an integer"):
            as_int(bad, "n")
    with pytest.raises(UQInputError, match=r"^n: 11 is out of range \(give a value >= 1 and <= 10"):
        as_int(11, "n", low=1, high=10)


def test_floats_are_finite_numbers_in_range():
    assert as_float(3, "x") == 3.0 and as_float(np.float32(0.5), "x") == 0.5
    assert as_float(math.inf, "x", finite=False) == math.inf
    for bad in (math.nan, math.inf, -math.inf, "1.0", True, None, 10**400):
        with pytest.raises(UQInputError, match=r"^x: "):
            as_float(bad, "x")
    with pytest.raises(UQInputError, match=r"^dt: must be positive, got 0"):
        as_float(0, "dt", low=0.0, low_open=True)
    with pytest.raises(UQInputError, match=r"give a value >= 0 and <= 1"):
        as_float(1.5, "p", low=0.0, high=1.0)


def test_booleans_are_booleans_and_choices_are_exact():
    assert as_bool(np.bool_(True), "b") is True
    for bad in ("no", "false", 0, 1, None):
        with pytest.raises(UQInputError, match=r"^b: must be true or false"):
            as_bool(bad, "b")
    assert as_choice(None, "s", (None, "lars")) is None
    with pytest.raises(UQInputError, match=r"did you mean 'matern52'"):
        as_choice("matern25", "kernel", ("rbf", "matern52"))
    with pytest.raises(UQInputError):
        as_choice(1, "k", (True, False))  # 1 == True, but it is not a boolean
    assert as_optional(None, as_int, "n") is None and as_optional(4.0, as_int, "n") == 4


def test_the_step_cap_names_the_option():
    assert check_steps(100.0, "t_end", 1000) == 100
    with pytest.raises(UQInputError, match=r"^t_end: .* more than max_steps = 1000 .*max_steps"):
        check_steps(1e12, "t_end", 1000)
    with pytest.raises(UQInputError, match="infinitely many"):
        check_steps(math.inf, "t_end", 1000)


def test_command_line_numbers_are_never_dropped():
    assert parse_numbers("27", "--set v") == 27.0
    assert parse_numbers("27,28", "--set v") == [27.0, 28.0]
    assert parse_numbers("[27, 28]", "--set v") == [27.0, 28.0]
    assert parse_numbers("[27]", "--set v") == [27.0]
    for bad in ("27,,28", "[27", "27]", "", ",", "27,", "nan", "abc", "[]"):
        with pytest.raises(UQInputError, match=r"^--set v: "):
            parse_numbers(bad, "--set v")


def test_good_options_still_build_and_the_step_cap_is_not_in_the_cache_key():
    wing = uqcore.load_model("delta-wing", n_chordwise=10.0, mesh=None, record_history=False)
    assert wing.n_chordwise == 10 and type(wing.n_chordwise) is int
    assert uqcore.load_model("delta-wing", max_steps=10**8).cache_key() == wing.cache_key()
    hopf = uqcore.load_model("hopf")
    assert uqcore.load_model("hopf", max_steps=10**9).cache_key() == hopf.cache_key()
    assert uqcore.load_model("hopf", t_end=200.0, dt=1e-4, max_steps=2 * 10**6).n_steps == 2 * 10**6
    with pytest.raises(UQInputError, match="max_steps"):
        uqcore.load_model("hopf", t_end=200.0, dt=1e-4, max_steps=10**6)


def test_surrogate_params_are_checked_without_data():
    for name, params, field in [
        ("gp", {"kernel": "nosuch"}, "surrogate.kernel"),
        ("pce", {"degree": -1}, "surrogate.degree"),
        ("quadratic", {"degree": 2.5}, "surrogate.degree"),
        ("change-surface", {"C": -1.0}, "surrogate.C"),
        ("two-region-quadratic", {"n_grid": 1}, "surrogate.n_grid"),
    ]:
        with pytest.raises(UQInputError) as err:
            uqcore.load_surrogate(name, **params).check_params()
        assert err.value.field == field
    for name in ("gp", "pce", "quadratic", "change-surface", "two-region-quadratic"):
        uqcore.load_surrogate(name).check_params()  # the defaults are valid


def test_saturation_options_name_the_field_with_its_prefix():
    from uqcore.options import check_saturation_cap, saturation_options

    assert saturation_options(1e-4, 5.0, 1e-4, "options.") == (1e-4, 5, 1e-4)
    for args, field in [
        ((0.0, 5, 1e-4), r"options\.saturation_tol"),
        ((1e-4, 0, 1e-4), r"options\.saturation_cycles"),
        ((1e-4, 2.5, 1e-4), r"options\.saturation_cycles"),
        ((1e-4, 5, -1.0), r"options\.saturation_floor"),
    ]:
        with pytest.raises(UQInputError, match="^" + field):
            saturation_options(*args, "options.")
    check_saturation_cap(1.2, 5, 5.0, "model.x.max_sim_time", 200)  # 6 periods of 0.2 s
    with pytest.raises(UQInputError, match=r"^model\.x\.max_sim_time: 1.1 s .* 6 oscillation"):
        check_saturation_cap(1.1, 5, 5.0, "model.x.max_sim_time", 200)
