"""Frozen references: bit for bit on the recording machine, to round-off elsewhere."""

from __future__ import annotations

import numpy as np
import pytest

from uqcore.frozen import RTOL_ELSEWHERE, assert_frozen, numerics_fingerprint, same_as_frozen

HERE = numerics_fingerprint()
ELSEWHERE = "0" * 16


def test_fingerprint_is_a_stable_short_hash():
    assert HERE == numerics_fingerprint()
    assert len(HERE) == 16 and int(HERE, 16) >= 0


def test_one_ulp_fails_here_and_passes_elsewhere():
    ref = np.array([1.0, 0.5, -3.0])
    new = np.nextafter(ref, 10.0)
    with pytest.raises(AssertionError):
        assert_frozen(new, ref, HERE)
    assert_frozen(new, ref, ELSEWHERE)
    assert_frozen(new, ref, None)
    assert not same_as_frozen(float(new[0]), 1.0, HERE)
    assert same_as_frozen(float(new[0]), 1.0, ELSEWHERE)


def test_a_real_change_fails_everywhere():
    ref = np.array([1.0, 2.0])
    with pytest.raises(AssertionError, match="another machine"):
        assert_frozen(ref * (1 + 10 * RTOL_ELSEWHERE), ref, ELSEWHERE)
    assert not same_as_frozen(1.0 + 1e-4, 1.0, ELSEWHERE)


def test_counts_and_words_are_compared_exactly_everywhere():
    assert not same_as_frozen(5001, 5000, ELSEWHERE)
    assert not same_as_frozen("lhs", "mc", ELSEWHERE)
    assert not same_as_frozen(True, False, ELSEWHERE)
    assert same_as_frozen(None, None, ELSEWHERE)
    assert same_as_frozen(float("nan"), float("nan"), ELSEWHERE)
