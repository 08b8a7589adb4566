"""Counts in messages agree with their nouns: ``1 training point``, ``2 training points``."""

from __future__ import annotations

import numpy as np
import pytest
from _core_plugin import CorePoly

from uqcore.errors import UQInputError, plural


def test_plural_says_one_thing_and_many_things():
    assert plural(1, "training point") == "1 training point"
    assert plural(0, "training point") == "0 training points"
    assert plural(2, "fold") == "2 folds"


def test_one_training_point_is_singular():
    sur = CorePoly(degree=1, distributions=[{"mean": 0.0, "std": 1.0}])
    with pytest.raises(UQInputError) as exc:
        sur.fit(np.zeros((1, 1)), np.zeros(1))
    message = str(exc.value)
    assert "only 1 training point was given" in message, message
    assert "2 coefficients" in message and "use at least 2 training points" in message


def test_many_training_points_are_plural():
    sur = CorePoly(degree=2, distributions=[{"mean": 0.0, "std": 1.0}] * 2)
    with pytest.raises(UQInputError, match="6 coefficients but only 5 training points were"):
        sur.fit(np.zeros((5, 2)), np.zeros(5))
