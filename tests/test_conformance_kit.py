"""uqcore.testing catches each broken contract it claims to check, and names the check."""

from __future__ import annotations

import numpy as np
import pytest
from uq_samplers.montecarlo import RandomMonteCarlo
from uq_surrogates.quadratic import QuadraticResponseSurface
from uq_testmodels.ishigami import Ishigami

from uqcore import hookimpl, testing
from uqcore.errors import UQInputError
from uqcore.model import InputSpec, Model, OutputSpec
from uqcore.plugins import get_registry, reset_registry
from uqcore.testing import CheckFailure


class Linear(Model):
    """y = a x: a correct model that the broken ones below modify."""

    name = "linear"
    inputs = (InputSpec("x", "1", 1.0, 0.0, 10.0), InputSpec("z", "1", 2.0))
    outputs = (OutputSpec("y", "1"),)

    def __init__(self, a: float = 2.0) -> None:
        self.a = a

    def _evaluate(self, batch):
        return {"y": self.a * batch["x"] + batch["z"]}


class Noisy(Linear):
    def _evaluate(self, batch):
        return {"y": self.a * batch["x"] + np.random.default_rng().normal(size=batch["x"].shape)}


class BatchDependent(Linear):
    def _evaluate(self, batch):
        return {"y": self.a * batch["x"] + batch["x"].mean()}


class Unstored(Linear):
    def __init__(self, a: float = 2.0) -> None:
        self.slope = a


class NaNAccepted(Linear):
    def prepare_inputs(self, inputs):  # skips the base validation
        return {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in inputs.items()} | {
            s.name: np.atleast_1d(np.asarray(inputs.get(s.name, s.nominal), dtype=float))
            for s in self.inputs
        }


class NoOutputs(Linear):
    outputs = ()


@pytest.mark.parametrize(
    ("model", "check", "why"),
    [(Noisy(), testing.check_model_deterministic, "differs"),
     (BatchDependent(), testing.check_model_batch_equals_single, "in the batch and"),
     (Unstored(), testing.check_model_options, "not stored"),
     (NaNAccepted(), testing.check_model_bad_input, "an unknown input name: accepted"),
     (NoOutputs(), testing.check_model_specs, "declares no outputs")],
)  # fmt: skip
def test_model_checks_catch_broken_models(model, check, why):
    with pytest.raises(
        CheckFailure, match=rf"^{check.__name__}\({type(model).__name__}\): .*{why}"
    ):
        check(model)
    check(Linear())  # the correct model passes the same check


class GlobalState(RandomMonteCarlo):
    def sample(self, parameters, n=None, seed=0):
        return np.column_stack([p.from_unit(np.random.rand(n)) for p in parameters])  # noqa: NPY002


class Swapped(RandomMonteCarlo):
    def sample(self, parameters, n=None, seed=0):
        return super().sample(parameters, n, seed)[:, ::-1]


class Unchecked(RandomMonteCarlo):
    def sample(self, parameters, n=None, seed=0):
        rng = np.random.Generator(np.random.PCG64(abs(seed)))
        return np.column_stack([p.from_unit(rng.random(max(int(n), 1))) for p in parameters])


@pytest.mark.parametrize(
    ("sampler", "check", "why"),
    [(GlobalState(), testing.check_sampler_deterministic, "the same seed gave different"),
     (Swapped(), testing.check_sampler_support, "column 0 is not in the units of .thickness."),
     (Unchecked(), testing.check_sampler_bad_input, "sample size 0: accepted")],
)  # fmt: skip
def test_sampler_checks_catch_broken_samplers(sampler, check, why):
    with pytest.raises(
        CheckFailure, match=rf"^{check.__name__}\({type(sampler).__name__}\): {why}"
    ):
        check(sampler)
    check(RandomMonteCarlo())


class FitReturnsNone(QuadraticResponseSurface):
    def fit(self, X, y):
        super().fit(X, y)


class ForgetsState(QuadraticResponseSurface):
    def _get_state(self):
        state = super()._get_state()
        state["coef_"] = state["coef_"] * 0.5
        return state


class SetsPlainAttribute(QuadraticResponseSurface):
    def fit(self, X, y):
        self.fitted = True
        return super().fit(X, y)


class Refuses(QuadraticResponseSurface):
    def fit(self, X, y):
        if len(X) < self.n_coefficients(np.shape(X)[1]):
            raise np.linalg.LinAlgError("singular matrix")
        return super().fit(X, y)


class _BrokenSurrogates:
    """Registers the broken surrogates, so they can be saved by name (as a plugin would)."""

    @hookimpl
    def register_surrogates(self, register):
        register("test-forgets-state", ForgetsState)


@pytest.fixture
def broken_registered():
    get_registry().add_plugin(_BrokenSurrogates(), package="uqcore-tests")
    yield
    reset_registry()


@pytest.mark.parametrize(
    ("surrogate", "check", "why"),
    [(FitReturnsNone(), testing.check_surrogate_fit_returns_self, "fit returned NoneType"),
     (ForgetsState(), testing.check_surrogate_json_roundtrip, "predicts differently"),
     (SetsPlainAttribute(), testing.check_surrogate_fit_returns_self, "without a trailing _"),
     (Refuses(), testing.check_surrogate_bad_input, "raised LinAlgError")],
)  # fmt: skip
def test_surrogate_checks_catch_broken_surrogates(surrogate, check, why, broken_registered):
    pattern = rf"^{check.__name__}\({type(surrogate).__name__}\): .*{why}"
    with pytest.raises(CheckFailure, match=pattern):
        check(surrogate)
    check(QuadraticResponseSurface())


def test_aggregate_lists_every_failed_check_and_passes_good_plugins():
    with pytest.raises(CheckFailure) as err:
        testing.check_model(BatchDependent)
    lines = str(err.value).splitlines()
    assert lines[0] == f"1 of {len(testing.MODEL_CHECKS)} checks failed:"
    assert lines[1].startswith("check_model_batch_equals_single(BatchDependent): sample 0 of 4")
    testing.check_model(Ishigami)  # a class is instantiated with its defaults
    testing.check_sampler(RandomMonteCarlo())
    testing.check_surrogate(QuadraticResponseSurface(), *testing.default_training_data(30, 1))


def test_given_inputs_replace_the_default_points():
    with pytest.raises(CheckFailure, match="inputs.x"):
        testing.check_model_output_shapes(Linear(), inputs={"x": [-1.0, 1.0]})
    with pytest.raises(UQInputError):
        Linear().evaluate({"x": [-1.0]})


def test_a_class_is_checked_as_its_default_instance_and_named():
    with pytest.raises(CheckFailure, match=r"^check_model_deterministic\(Noisy\): "):
        testing.check_model_deterministic(Noisy)
