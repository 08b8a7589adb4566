import hashlib
import json

import numpy as np
import pytest

from uqcore.errors import UQInputError
from uqcore.model import InputSpec, Model, OutputSpec


class Square(Model):
    name = "square"
    inputs = (InputSpec("x", "m", 1.0, lower=0.0), InputSpec("k", "-", 2.0))
    outputs = (OutputSpec("y", "m^2"),)

    def __init__(self, offset: float = 0.0):
        self.offset = offset

    def _evaluate(self, batch):
        y = batch["k"] * batch["x"] ** 2 + self.offset
        y = np.where(batch["x"] > 10, np.inf, y)
        return {"y": y}


def test_missing_inputs_take_nominal_values_and_broadcast():
    out = Square().evaluate({"x": [0.0, 1.0, 3.0]})
    np.testing.assert_array_equal(out["y"], [0.0, 2.0, 18.0])
    assert out.failures == {}
    assert out.ok.all()


def test_non_finite_outputs_are_failures_not_numbers():
    out = Square().evaluate({"x": [1.0, 11.0, 2.0]})
    assert set(out.failures) == {1}
    assert "non-finite y" in out.failures[1]
    assert np.isnan(out["y"][1])
    np.testing.assert_array_equal(out["y"][[0, 2]], [2.0, 8.0])
    np.testing.assert_array_equal(out.ok, [True, False, True])


def test_bad_inputs_name_the_field():
    with pytest.raises(UQInputError, match=r"^inputs\.xx: .*did you mean 'x'"):
        Square().evaluate({"xx": [1.0]})
    with pytest.raises(UQInputError, match=r"^inputs\.x: .*below the valid range"):
        Square().evaluate({"x": [-1.0]})
    with pytest.raises(UQInputError, match=r"^inputs: "):
        Square().evaluate({"x": [1.0, 2.0], "k": [1.0, 2.0, 3.0]})
    with pytest.raises(UQInputError, match=r"^inputs\.x: contains NaN"):
        Square().evaluate({"x": [np.nan]})


def test_options_and_cache_key():
    assert Square(offset=1.5).get_options() == {"offset": 1.5}
    assert Square(1.0).cache_key() == Square(1.0).cache_key()
    assert Square(1.0).cache_key() != Square(2.0).cache_key()
    described = Square().describe()
    assert [i["name"] for i in described["inputs"]] == ["x", "k"]


def test_numerics_revision_changes_the_key_only_when_set(monkeypatch):
    payload = {"model": f"{__name__}.Square", "options": Square(1.0).result_options()}
    legacy = hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]
    assert Square.numerics_revision == 0
    assert Square(1.0).cache_key() == legacy  # revision 0: the key from before revisions
    monkeypatch.setattr(Square, "numerics_revision", 1)
    first = Square(1.0).cache_key()
    monkeypatch.setattr(Square, "numerics_revision", 2)
    assert len({legacy, first, Square(1.0).cache_key()}) == 3
