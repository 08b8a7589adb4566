"""Conformance checks for plugin authors, modelled on scikit-learn's ``check_estimator``.

A package that provides a model, a sampler or a surrogate calls these in its own tests::

    from uqcore.testing import check_model, check_sampler, check_surrogate

    def test_borehole_conforms():
        check_model(Borehole())

Each aggregate (:func:`check_model`, :func:`check_sampler`, :func:`check_surrogate`) runs
every check of its kind and raises one :class:`CheckFailure` listing each check that failed
and why. The single checks are public too (``MODEL_CHECKS``, ``SAMPLER_CHECKS``,
``SURROGATE_CHECKS``), so a test suite can parametrize over them and mark one case as an
expected failure::

    @pytest.mark.parametrize("check", MODEL_CHECKS, ids=lambda c: c.__name__)
    def test_model(check):
        check(Borehole())

What is checked is the contract of ``docs/plugins.md``: declared inputs and outputs, options
that rebuild the same model, output shapes, determinism, a batch equal bit for bit to its
samples evaluated one at a time, bad input rejected with :class:`~uqcore.errors.UQInputError`,
seeded samplers that ignore global random state, ``fit`` returning ``self`` and a JSON round
trip that predicts identically. The checks use few and small evaluations; give a model
options that make it cheap (a short simulated time).
"""

from __future__ import annotations

import functools
import inspect
import json
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uqcore.errors import UQInputError
from uqcore.model import InputSpec, Model, ModelOutputs, OutputSpec
from uqcore.params import RandomParameter
from uqcore.sampler import Sampler
from uqcore.surrogate import Surrogate

Array = NDArray[np.float64]
T = TypeVar("T")

__all__ = [
    "MODEL_CHECKS",
    "SAMPLER_CHECKS",
    "SURROGATE_CHECKS",
    "CheckFailure",
    "check_model",
    "check_sampler",
    "check_surrogate",
    "default_inputs",
    "default_parameters",
    "default_training_data",
]


class CheckFailure(AssertionError):
    """A plugin broke a contract; the message names the check and says why."""


def _check(func: Callable[..., None]) -> Callable[..., None]:
    """Prefix every failure of ``func`` with its name and the object checked."""

    @functools.wraps(func)
    def wrapper(obj: Any, *args: Any, **kwargs: Any) -> None:
        name = obj.__name__ if isinstance(obj, type) else type(obj).__name__
        label = f"{func.__name__}({name})"
        try:
            func(obj, *args, **kwargs)
        except CheckFailure as exc:
            raise CheckFailure(f"{label}: {exc}") from exc
        except Exception as exc:
            raise CheckFailure(f"{label}: raised {type(exc).__name__}: {exc}") from exc

    return wrapper


def _instance(obj: T | type[T]) -> T:
    return obj() if isinstance(obj, type) else obj


def _raises_input_error(action: Callable[[], Any], what: str) -> None:
    try:
        action()
    except UQInputError as exc:
        if "\n" in str(exc):
            raise CheckFailure(f"{what}: the UQInputError spans several lines") from exc
        return
    except Exception as exc:
        raise CheckFailure(
            f"{what}: raised {type(exc).__name__}: {exc} instead of uqcore.errors.UQInputError"
        ) from exc
    raise CheckFailure(f"{what}: accepted without an error (expected UQInputError)")


def _same(a: ArrayLike, b: ArrayLike) -> bool:
    """Bit-identical arrays (NaN equal to NaN)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def _first_difference(a: ArrayLike, b: ArrayLike) -> str:
    """Where ``a`` and ``b`` differ most (shape, dtype, or the largest difference)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return f"shapes {a.shape} and {b.shape}"
    if a.dtype != b.dtype:
        return f"dtypes {a.dtype} and {b.dtype}"
    x, y = a.ravel().astype(float), b.ravel().astype(float)
    gap = np.where(np.isnan(x) & np.isnan(y), 0.0, np.abs(x - y))
    i = int(np.argmax(np.where(np.isnan(gap), np.inf, gap))) if gap.size else 0
    return f"element {i}: {a.ravel()[i]!r} vs {b.ravel()[i]!r}"


# -- models -----------------------------------------------------------------------------
def default_inputs(model: Model, n: int = 4, seed: int = 0) -> dict[str, Array]:
    """``n`` points near the nominal values: each input within 5 % of its nominal value
    (of its range when the nominal value is 0), inside the declared bounds."""
    rng = np.random.Generator(np.random.PCG64(seed))
    out: dict[str, Array] = {}
    for spec in model.inputs:
        if spec.nominal != 0:
            spread = 0.05 * abs(spec.nominal)
        elif spec.lower is not None and spec.upper is not None:
            spread = 0.05 * (spec.upper - spec.lower)
        else:
            spread = 0.05
        value = spec.nominal + spread * rng.uniform(-1.0, 1.0, n)
        lo = -np.inf if spec.lower is None else spec.lower
        hi = np.inf if spec.upper is None else spec.upper
        out[spec.name] = np.clip(value, lo, hi)
    return out


def _model_inputs(model: Model, inputs: Mapping[str, ArrayLike] | None) -> dict[str, Array]:
    if inputs is None:
        return default_inputs(model)
    return {k: np.asarray(v, dtype=float) for k, v in inputs.items()}


def _n_samples(inputs: Mapping[str, Array]) -> int:
    return max((np.atleast_1d(v).shape[0] for v in inputs.values()), default=1)


@_check
def check_model_specs(model: Model, inputs: Mapping[str, ArrayLike] | None = None) -> None:
    """``inputs`` and ``outputs`` are tuples of uniquely named InputSpec / OutputSpec; every
    nominal value is finite and inside its bounds."""
    model = _instance(model)
    if not isinstance(model, Model):
        raise CheckFailure(f"{type(model).__name__} is not a uqcore.model.Model subclass")
    for attr, spec_type in (("inputs", InputSpec), ("outputs", OutputSpec)):
        specs = getattr(model, attr)
        if not isinstance(specs, tuple) or not all(isinstance(s, spec_type) for s in specs):
            raise CheckFailure(f"{attr} must be a tuple of {spec_type.__name__}")
        names = [s.name for s in specs]
        if len(set(names)) != len(names):
            raise CheckFailure(f"{attr} repeat a name: {names}")
        if attr == "outputs" and not specs:
            raise CheckFailure("declares no outputs")
    for spec in model.inputs:
        if not math.isfinite(spec.nominal):
            raise CheckFailure(f"input {spec.name!r}: nominal value {spec.nominal!r}")
        if (spec.lower is not None and spec.nominal < spec.lower) or (
            spec.upper is not None and spec.nominal > spec.upper
        ):
            raise CheckFailure(f"input {spec.name!r}: nominal value outside its bounds")


@_check
def check_model_options(model: Model, inputs: Mapping[str, ArrayLike] | None = None) -> None:
    """Every ``__init__`` option is stored under its name, JSON-serializable, and
    ``type(model)(**model.get_options())`` is the same model (same ``cache_key``)."""
    model = _instance(model)
    for name in model.option_names():
        if not hasattr(model, name):
            raise CheckFailure(f"option {name!r} is not stored as an attribute of that name")
    options = model.get_options()
    try:
        json.dumps(options)
    except TypeError as exc:
        raise CheckFailure(f"get_options() is not JSON-serializable: {exc}") from exc
    rebuilt = type(model)(**options)
    if rebuilt.get_options() != options:
        raise CheckFailure("rebuilding from get_options() gives different options")
    if rebuilt.cache_key() != model.cache_key() or model.cache_key() != model.cache_key():
        raise CheckFailure("cache_key() differs between equal models")


@_check
def check_model_output_shapes(model: Model, inputs: Mapping[str, ArrayLike] | None = None) -> None:
    """``evaluate`` returns ModelOutputs with every declared output as an ``(n, ...)`` float
    array, failures indexed inside the batch, and evaluates the nominal point for ``{}``."""
    model = _instance(model)
    batch = _model_inputs(model, inputs)
    n = _n_samples(batch)
    out = model.evaluate(batch)
    if not isinstance(out, ModelOutputs):
        raise CheckFailure(f"evaluate returned {type(out).__name__}, not ModelOutputs")
    for spec in model.outputs:
        if spec.name not in out:
            continue  # optional outputs (enabled by an option) may be absent
        value = np.asarray(out[spec.name])
        if value.shape[:1] != (n,) or value.dtype != np.float64:
            raise CheckFailure(f"output {spec.name!r}: {value.dtype} {value.shape} for {n} samples")
    if not any(spec.name in out for spec in model.outputs):
        raise CheckFailure("evaluate returned none of the declared outputs")
    if not all(isinstance(i, int) and 0 <= i < n for i in out.failures):
        raise CheckFailure(f"failures {sorted(out.failures)} are not sample indices < {n}")
    if out.ok.shape != (n,):
        raise CheckFailure(f"ok mask of shape {out.ok.shape} for {n} samples")
    nominal = model.evaluate({})
    if any(
        np.asarray(nominal[s.name]).shape[:1] != (1,) for s in model.outputs if s.name in nominal
    ):
        raise CheckFailure("evaluate({}) must evaluate one sample, the nominal point")


def _outputs_equal(model: Model, a: ModelOutputs, b: ModelOutputs, what: str) -> None:
    for spec in model.outputs:
        if (spec.name in a) != (spec.name in b):
            raise CheckFailure(f"{what}: output {spec.name!r} present in only one of them")
        if spec.name in a and not _same(a[spec.name], b[spec.name]):
            diff = _first_difference(a[spec.name], b[spec.name])
            raise CheckFailure(f"{what}: output {spec.name!r} differs at {diff}")
    if set(a.failures) != set(b.failures):
        raise CheckFailure(f"{what}: failures {sorted(a.failures)} vs {sorted(b.failures)}")


@_check
def check_model_deterministic(model: Model, inputs: Mapping[str, ArrayLike] | None = None) -> None:
    """The same inputs give bit-identical outputs, on the same and on a rebuilt instance."""
    model = _instance(model)
    batch = _model_inputs(model, inputs)
    first = model.evaluate(batch)
    _outputs_equal(model, first, model.evaluate(batch), "a second evaluate")
    rebuilt = type(model)(**model.get_options())
    _outputs_equal(model, first, rebuilt.evaluate(batch), "a rebuilt model")


@_check
def check_model_batch_equals_single(
    model: Model, inputs: Mapping[str, ArrayLike] | None = None
) -> None:
    """A sample's outputs do not depend on its batch: a batch equals its samples evaluated
    one at a time, bit for bit (results are exact whatever the batch size or executor)."""
    model = _instance(model)
    batch = _model_inputs(model, inputs)
    n = _n_samples(batch)
    together = model.evaluate(batch)
    for i in range(n):
        one = model.evaluate({k: np.atleast_1d(v)[i : i + 1] for k, v in batch.items()})
        for spec in model.outputs:
            if spec.name not in together:
                continue
            a, b = np.asarray(together[spec.name])[i], np.asarray(one[spec.name])[0]
            if not _same(a, b):
                raise CheckFailure(
                    f"sample {i} of {n}: output {spec.name!r} is {a!r} in the batch and {b!r} alone"
                )
        if (i in together.failures) != (0 in one.failures):
            raise CheckFailure(f"sample {i} of {n} fails in only one of batch and single run")


@_check
def check_model_bad_input(model: Model, inputs: Mapping[str, ArrayLike] | None = None) -> None:
    """Unknown names, NaN, values out of range and batches of unequal lengths raise
    UQInputError (one line), never a traceback from inside the model."""
    model = _instance(model)
    if not model.inputs:
        return
    first = model.inputs[0]
    _raises_input_error(
        lambda: model.evaluate({"no_such_input_xyz": [1.0]}), "an unknown input name"
    )
    _raises_input_error(lambda: model.evaluate({first.name: [math.nan]}), "a NaN input")
    if first.lower is not None:
        below = first.lower - max(1.0, abs(first.lower))
        _raises_input_error(lambda: model.evaluate({first.name: [below]}), "an input below range")
    if first.upper is not None:
        above = first.upper + max(1.0, abs(first.upper))
        _raises_input_error(lambda: model.evaluate({first.name: [above]}), "an input above range")
    if len(model.inputs) > 1:
        second = model.inputs[1]
        unequal = {first.name: [first.nominal] * 2, second.name: [second.nominal] * 3}
        _raises_input_error(lambda: model.evaluate(unequal), "inputs of unequal lengths")


MODEL_CHECKS: tuple[Callable[..., None], ...] = (
    check_model_specs,
    check_model_options,
    check_model_output_shapes,
    check_model_deterministic,
    check_model_batch_equals_single,
    check_model_bad_input,
)


# -- samplers ---------------------------------------------------------------------------
def default_parameters() -> list[RandomParameter]:
    """Four parameters of different distributions and scales (the paper's thickness and
    modulus among them), so that a mixed-up column or unit shows."""
    return [
        RandomParameter("thickness", "normal", {"mean": 1.6e-3, "std": 8e-5}),
        RandomParameter("modulus", "lognormal", {"mean": 3.3e9, "std": 3.3e8}),
        RandomParameter("speed", "uniform", {"lower": 100.0, "upper": 101.0}),
        RandomParameter("angle", "truncnormal", {"mean": 0.0, "std": 1.0, "lower": -1.0, "upper": 2.0}),
    ]  # fmt: skip


def _draw(sampler: Sampler, parameters: Sequence[RandomParameter], seed: int = 3) -> Array:
    d = len(parameters)
    n = (sampler.design_size(d) or 1) if sampler.fixed_size else 16
    return np.asarray(sampler.sample(list(parameters), n, seed=seed))


@_check
def check_sampler_shape(
    sampler: Sampler, parameters: Sequence[RandomParameter] | None = None
) -> None:
    """An ``(n, d)`` float array of finite values; ``n`` as asked, or ``design_size(d)`` for a
    fixed-size design."""
    sampler = _instance(sampler)
    params = default_parameters() if parameters is None else list(parameters)
    d = len(params)
    if sampler.fixed_size:
        n = sampler.design_size(d)
        if not isinstance(n, int) or n < 1:
            raise CheckFailure(f"fixed_size is set but design_size({d}) is {n!r}")
        sizes = [n]
    else:
        sizes = [1, 8, 16]
    for n in sizes:
        x = np.asarray(sampler.sample(params, n, seed=0))
        if x.shape != (n, d) or x.dtype != np.float64:
            raise CheckFailure(
                f"sample(n={n}) gave {x.dtype} {x.shape}, expected float64 ({n}, {d})"
            )
        if not np.all(np.isfinite(x)):
            raise CheckFailure(f"sample(n={n}) has non-finite values")


@_check
def check_sampler_support(
    sampler: Sampler, parameters: Sequence[RandomParameter] | None = None
) -> None:
    """Column ``j`` belongs to parameter ``j``: each column lies in its parameter's support
    (the default parameters' supports do not overlap where it matters)."""
    sampler = _instance(sampler)
    params = default_parameters() if parameters is None else list(parameters)
    x = _draw(sampler, params)
    for j, p in enumerate(params):
        lo, hi = p.support()
        if not np.all((x[:, j] >= lo) & (x[:, j] <= hi)):
            raise CheckFailure(f"column {j} leaves the support [{lo:g}, {hi:g}] of {p.name!r}")
        if p.distribution == "normal" and not np.all(np.abs(x[:, j] - p.mean) < 10 * p.std):
            raise CheckFailure(f"column {j} is not in the units of {p.name!r} (mean {p.mean:g})")


@_check
def check_sampler_deterministic(
    sampler: Sampler, parameters: Sequence[RandomParameter] | None = None
) -> None:
    """The same seed gives bit-identical points, on a rebuilt instance too, whatever the
    global random state (no ``np.random.seed``, no ``random``)."""
    sampler = _instance(sampler)
    params = default_parameters() if parameters is None else list(parameters)
    # the legacy global state, on purpose: a sampler must not read it
    state = np.random.get_state()  # noqa: NPY002
    try:
        np.random.seed(1)  # noqa: NPY002
        first = _draw(sampler, params)
        np.random.seed(2)  # noqa: NPY002
        again = _draw(sampler, params)
    finally:
        np.random.set_state(state)  # noqa: NPY002
    if not _same(first, again):
        raise CheckFailure(
            f"the same seed gave different points ({_first_difference(first, again)})"
        )
    rebuilt = type(sampler)(**sampler.get_params())
    if not _same(first, _draw(rebuilt, params)):
        raise CheckFailure("type(sampler)(**sampler.get_params()) draws different points")
    if not sampler.fixed_size and _same(first, _draw(sampler, params, seed=4)):
        raise CheckFailure("seeds 3 and 4 gave the same points (the seed is ignored)")


@_check
def check_sampler_bad_input(
    sampler: Sampler, parameters: Sequence[RandomParameter] | None = None
) -> None:
    """A sample size that is not a positive integer and a negative seed raise UQInputError
    (for designs whose size the sampler chooses)."""
    sampler = _instance(sampler)
    params = default_parameters() if parameters is None else list(parameters)
    if sampler.fixed_size:
        return
    for n in (0, -3, 2.5):
        _raises_input_error(
            functools.partial(sampler.sample, params, n, seed=0),  # type: ignore[arg-type]
            f"sample size {n!r}",
        )
    _raises_input_error(lambda: sampler.sample(params, 4, seed=-1), "seed -1")


SAMPLER_CHECKS: tuple[Callable[..., None], ...] = (
    check_sampler_shape,
    check_sampler_support,
    check_sampler_deterministic,
    check_sampler_bad_input,
)


# -- surrogates -------------------------------------------------------------------------
def default_training_data(n: int = 40, seed: int = 0) -> tuple[Array, Array]:
    """``n`` points in ``[0.8, 1.2]^2`` (positive, as the change-line surrogates need) and a
    smooth response with a small jump, so that two-region surrogates find two regions."""
    rng = np.random.Generator(np.random.PCG64(seed))
    X = 1.0 + 0.2 * rng.uniform(-1.0, 1.0, (n, 2))
    p = X[:, 0] * X[:, 1]
    y = np.where(p > 0.95, 0.2 + 3.0 * (p - 0.95) + 0.5 * (X[:, 0] - 1) ** 2, 0.0)
    return X, y


def _training(
    surrogate: Surrogate, X: ArrayLike | None, y: ArrayLike | None
) -> tuple[Array, Array]:
    if X is None or y is None:
        return default_training_data()
    return np.asarray(X, dtype=float), np.asarray(y, dtype=float)


@_check
def check_surrogate_fit_returns_self(
    surrogate: Surrogate, X: ArrayLike | None = None, y: ArrayLike | None = None
) -> None:
    """``fit`` returns self, sets only attributes ending in ``_`` and leaves the
    ``__init__`` parameters as they were (the scikit-learn contract)."""
    from sklearn.base import clone

    surrogate = clone(_instance(surrogate))
    X, y = _training(surrogate, X, y)
    before = repr(surrogate.get_params(deep=False))
    public = {k for k in vars(surrogate) if not k.startswith("_")}
    result = surrogate.fit(X, y)
    if result is not surrogate:
        raise CheckFailure(f"fit returned {type(result).__name__}, not self")
    if repr(surrogate.get_params(deep=False)) != before:
        raise CheckFailure("fit changed the __init__ parameters")
    new = {k for k in vars(surrogate) if not k.startswith("_")} - public
    if any(not k.endswith("_") for k in new):
        raise CheckFailure(f"fit set attributes without a trailing _: {sorted(new)}")
    signature = inspect.signature(type(surrogate).__init__)
    if any(p.kind is p.VAR_KEYWORD for p in signature.parameters.values()):
        raise CheckFailure("__init__ takes **kwargs; list every parameter explicitly")


@_check
def check_surrogate_predict_shape(
    surrogate: Surrogate, X: ArrayLike | None = None, y: ArrayLike | None = None
) -> None:
    """``predict`` gives one finite float per row, and ``n_coefficients(d)`` is a positive
    integer no larger than the training set it was fitted on."""
    from sklearn.base import clone

    surrogate = clone(_instance(surrogate))
    X, y = _training(surrogate, X, y)
    needed = surrogate.n_coefficients(X.shape[1])
    if not isinstance(needed, (int, np.integer)) or needed < 1 or needed > X.shape[0]:
        raise CheckFailure(f"n_coefficients({X.shape[1]}) is {needed!r} for {X.shape[0]} points")
    pred = np.asarray(surrogate.fit(X, y).predict(X))
    if pred.shape != (X.shape[0],) or not np.all(np.isfinite(pred)):
        raise CheckFailure(
            f"predict gave {pred.dtype} {pred.shape}, expected ({X.shape[0]},) finite"
        )


@_check
def check_surrogate_deterministic(
    surrogate: Surrogate, X: ArrayLike | None = None, y: ArrayLike | None = None
) -> None:
    """Two fits on the same data predict bit-identically, and so do two predictions."""
    from sklearn.base import clone

    surrogate = _instance(surrogate)
    X, y = _training(surrogate, X, y)
    a = clone(surrogate).fit(X, y)
    b = clone(surrogate).fit(X, y)
    pa, pb = a.predict(X), b.predict(X)
    if not _same(pa, pb):
        raise CheckFailure(f"two fits predict differently ({_first_difference(pa, pb)})")
    again = a.predict(X)
    if not _same(pa, again):
        raise CheckFailure(f"two predictions differ ({_first_difference(pa, again)})")


#: Relative tolerance of batch against single-row predictions: a prediction is a BLAS
#: product whose summation order may depend on the number of rows (a few ulps).
BATCH_RTOL = 1e-12


@_check
def check_surrogate_batch_equals_single(
    surrogate: Surrogate, X: ArrayLike | None = None, y: ArrayLike | None = None
) -> None:
    """A row's prediction does not depend on its batch: all rows at once equal each row
    alone, to ``BATCH_RTOL`` (rounding of the linear algebra, nothing more)."""
    from sklearn.base import clone

    surrogate = _instance(surrogate)
    X, y = _training(surrogate, X, y)
    fitted = clone(surrogate).fit(X, y)
    # new points, as a study predicts Monte Carlo samples (a training point can sit exactly
    # on a fitted region boundary, where rounding decides its side)
    rng = np.random.Generator(np.random.PCG64(1))
    X_new = rng.uniform(X.min(axis=0), X.max(axis=0), (64, X.shape[1]))
    together = fitted.predict(X_new)
    single = np.concatenate([fitted.predict(X_new[i : i + 1]) for i in range(X_new.shape[0])])
    scale = float(np.max(np.abs(together), initial=0.0))
    if not np.allclose(together, single, rtol=BATCH_RTOL, atol=BATCH_RTOL * scale):
        raise CheckFailure(
            f"batch and single-row predictions differ ({_first_difference(together, single)})"
        )


@_check
def check_surrogate_json_roundtrip(
    surrogate: Surrogate, X: ArrayLike | None = None, y: ArrayLike | None = None
) -> None:
    """``to_dict`` is JSON text that ``Surrogate.from_dict`` turns back into the same class
    with the same parameters, predicting bit-identically."""
    from sklearn.base import clone

    fitted = clone(_instance(surrogate)).fit(*_training(surrogate, X, y))
    X, _ = _training(surrogate, X, y)
    text = json.dumps(fitted.to_dict())
    loaded = Surrogate.from_dict(json.loads(text))
    if type(loaded) is not type(fitted):
        raise CheckFailure(f"from_dict gave {type(loaded).__name__}")
    if repr(loaded.get_params(deep=False)) != repr(fitted.get_params(deep=False)):
        raise CheckFailure("from_dict changed the parameters")
    pa, pb = fitted.predict(X), loaded.predict(X)
    if not _same(pa, pb):
        raise CheckFailure(
            f"the loaded surrogate predicts differently ({_first_difference(pa, pb)})"
        )
    if json.dumps(loaded.to_dict()) != text:
        raise CheckFailure("to_dict of the loaded surrogate differs from the saved one")


@_check
def check_surrogate_bad_input(
    surrogate: Surrogate, X: ArrayLike | None = None, y: ArrayLike | None = None
) -> None:
    """Fewer training points than ``n_coefficients`` raise UQInputError (the study's
    too-few-points message), not a numerical error."""
    from sklearn.base import clone

    X, y = _training(surrogate, X, y)
    needed: int = _instance(surrogate).n_coefficients(X.shape[1])
    if needed > 1:
        few = clone(_instance(surrogate))
        _raises_input_error(
            lambda: few.fit(X[: needed - 1], y[: needed - 1]), f"{needed - 1} points"
        )


SURROGATE_CHECKS: tuple[Callable[..., None], ...] = (
    check_surrogate_fit_returns_self,
    check_surrogate_predict_shape,
    check_surrogate_deterministic,
    check_surrogate_batch_equals_single,
    check_surrogate_json_roundtrip,
    check_surrogate_bad_input,
)


# -- aggregates -------------------------------------------------------------------------
def _run_all(checks: Sequence[Callable[..., None]], obj: Any, **data: Any) -> None:
    failures = []
    for check in checks:
        try:
            check(obj, **data)
        except CheckFailure as exc:
            failures.append(str(exc))
    if failures:
        raise CheckFailure(
            f"{len(failures)} of {len(checks)} checks failed:\n" + "\n".join(failures)
        )


def check_model(model: Model | type[Model], inputs: Mapping[str, ArrayLike] | None = None) -> None:
    """Run every model check; ``inputs`` (name -> (n,) array) replaces :func:`default_inputs`.

    Raises :class:`CheckFailure` naming each failed check and why.
    """
    _run_all(MODEL_CHECKS, _instance(model), inputs=inputs)


def check_sampler(
    sampler: Sampler | type[Sampler], parameters: Sequence[RandomParameter] | None = None
) -> None:
    """Run every sampler check on ``parameters`` (default :func:`default_parameters`)."""
    _run_all(SAMPLER_CHECKS, _instance(sampler), parameters=parameters)


def check_surrogate(
    surrogate: Surrogate | type[Surrogate], X: ArrayLike | None = None, y: ArrayLike | None = None
) -> None:
    """Run every surrogate check on training data ``X, y`` (default
    :func:`default_training_data`). The scikit-learn checks
    (``sklearn.utils.estimator_checks.parametrize_with_checks``) complement these."""
    _run_all(SURROGATE_CHECKS, _instance(surrogate), X=X, y=y)
