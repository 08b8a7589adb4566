"""The Model interface: named inputs in, named outputs out, a batch at a time.

A model is configured once (mesh sizes, mode counts, fidelity: constructor options) and
then evaluated on batches of thousands of samples. ``evaluate`` takes a mapping of input
name to a 1-D array and returns a :class:`ModelOutputs`, a dict of output name to array,
which also records the samples that failed (a diverged time march, say) with a reason.
A failed sample's outputs are NaN and must never be read as numbers.
"""

from __future__ import annotations

import hashlib
import inspect
import json
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uqcore.errors import UQInputError


@dataclass(frozen=True)
class InputSpec:
    """One model input: name, unit, nominal value and valid range (None: unbounded)."""

    name: str
    unit: str
    nominal: float
    lower: float | None = None
    upper: float | None = None
    description: str = ""


@dataclass(frozen=True)
class OutputSpec:
    """One model output: name, unit and meaning."""

    name: str
    unit: str
    description: str = ""


class ModelOutputs(dict):
    """Output arrays by name, plus ``failures``: sample index -> reason.

    Outputs of failed samples are NaN.
    """

    def __init__(self, *args: Any, failures: Mapping[int, str] | None = None, **kw: Any) -> None:
        super().__init__(*args, **kw)
        self.failures: dict[int, str] = dict(failures or {})

    @property
    def ok(self) -> NDArray[np.bool_]:
        """Boolean mask of the samples that succeeded."""
        n = len(next(iter(self.values()))) if self else 0
        mask = np.ones(n, dtype=bool)
        if self.failures:
            mask[list(self.failures)] = False
        return mask


class Model:
    """Base class of every model plugin.

    Subclasses set ``inputs`` and ``outputs`` (tuples of :class:`InputSpec` and
    :class:`OutputSpec`), take their options as explicit keyword arguments of ``__init__``
    stored under the same attribute names (as scikit-learn estimators do), and implement
    :meth:`_evaluate`. Options are checked in ``__init__`` with the helpers of
    :mod:`uqcore.options` (ints are ints, booleans are booleans, numbers finite and in
    range), so a bad option is a one-line error before any computing.
    """

    name: ClassVar[str] = "model"
    inputs: tuple[InputSpec, ...] = ()
    outputs: tuple[OutputSpec, ...] = ()
    #: Options that bound the work but never change a result (``max_steps``): left out of
    #: :meth:`cache_key`, so raising a bound reuses the stored evaluations.
    non_result_options: ClassVar[tuple[str, ...]] = ()
    #: False for a model that must get all its runs of a study in one call (a job
    #: submitted once, say): an adaptive design, whose runs depend on earlier results,
    #: refuses it.
    callable_repeatedly: ClassVar[bool] = True
    #: Bump when a change of the model's code changes its results, even by round-off, so
    #: that evaluations stored before are not reused (a resumed study would otherwise mix
    #: old and new bits). 0, the default, leaves :meth:`cache_key` as it was before the
    #: revision existed.
    numerics_revision: ClassVar[int] = 0

    # -- options -------------------------------------------------------------------------
    @classmethod
    def option_names(cls) -> list[str]:
        sig = inspect.signature(cls.__init__)
        return [
            p.name
            for p in sig.parameters.values()
            if p.name != "self" and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
        ]

    def get_options(self) -> dict[str, Any]:
        """The constructor options of this instance (JSON-serializable values)."""
        return {name: getattr(self, name) for name in self.option_names()}

    def result_options(self) -> dict[str, Any]:
        """The options that decide results, as hashed by :meth:`cache_key`: all but
        ``non_result_options``. A model may also leave out options whose value leaves its
        results as they were before the option existed, so stored evaluations keep their
        keys."""
        return {k: v for k, v in self.get_options().items() if k not in self.non_result_options}

    def cache_key(self) -> str:
        """A stable hash of the model class, its options and its numerics revision, for
        stores and caches."""
        payload: dict[str, Any] = {
            "model": f"{type(self).__module__}.{type(self).__qualname__}",
            "options": self.result_options(),
        }
        if self.numerics_revision:
            payload["numerics_revision"] = self.numerics_revision
        text = json.dumps(payload, sort_keys=True, default=_json_default)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    # -- inputs --------------------------------------------------------------------------
    def input_names(self) -> list[str]:
        return [spec.name for spec in self.inputs]

    def output_names(self) -> list[str]:
        return [spec.name for spec in self.outputs]

    def prepare_inputs(self, inputs: Mapping[str, ArrayLike]) -> dict[str, NDArray[np.float64]]:
        """Validate names and values, fill missing inputs with nominal values, broadcast."""
        known = {spec.name: spec for spec in self.inputs}
        for name in inputs:
            if name not in known:
                import difflib

                close = difflib.get_close_matches(name, list(known), n=1)
                fix = f"did you mean {close[0]!r}?" if close else f"inputs are {', '.join(known)}"
                raise UQInputError(f"inputs.{name}", f"not an input of model {self.name!r}", fix)
        arrays = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in inputs.items()}
        sizes = {a.shape[0] for a in arrays.values() if a.shape[0] != 1}
        if len(sizes) > 1:
            raise UQInputError(
                "inputs",
                f"arrays have different lengths {sorted(sizes)}",
                "give every input the same number of samples",
            )
        n = sizes.pop() if sizes else 1
        batch: dict[str, NDArray[np.float64]] = {}
        for name, spec in known.items():
            value = arrays.get(name, np.array([spec.nominal]))
            if value.ndim != 1:
                raise UQInputError(f"inputs.{name}", "must be a 1-D array of samples")
            value = np.broadcast_to(value, (n,)).astype(float)
            if not np.all(np.isfinite(value)):
                raise UQInputError(f"inputs.{name}", "contains NaN or infinity")
            if spec.lower is not None and np.any(value < spec.lower):
                raise UQInputError(
                    f"inputs.{name}",
                    f"value {value.min():g} below the valid range",
                    f"keep {name} >= {spec.lower:g} {spec.unit}",
                )
            if spec.upper is not None and np.any(value > spec.upper):
                raise UQInputError(
                    f"inputs.{name}",
                    f"value {value.max():g} above the valid range",
                    f"keep {name} <= {spec.upper:g} {spec.unit}",
                )
            batch[name] = value
        return batch

    # -- evaluation ----------------------------------------------------------------------
    def evaluate(self, inputs: Mapping[str, ArrayLike]) -> ModelOutputs:
        """Evaluate a batch: ``{input: (n,) array}`` -> ``{output: (n,) array}``."""
        batch = self.prepare_inputs(inputs)
        n = len(next(iter(batch.values()))) if batch else 1
        raw = self._evaluate(batch)
        failures = dict(getattr(raw, "failures", {}))
        out = ModelOutputs(failures=failures)
        for spec in self.outputs:
            if spec.name not in raw:
                continue
            value = np.asarray(raw[spec.name], dtype=float)
            if value.shape[:1] != (n,):
                raise RuntimeError(
                    f"model {self.name!r} returned {spec.name} of shape {value.shape} for {n} samples"
                )
            bad = ~np.isfinite(value.reshape(n, -1)).all(axis=1)
            for i in np.flatnonzero(bad):
                failures.setdefault(int(i), f"non-finite {spec.name}")
            out[spec.name] = value
        for key, value in raw.items():  # extra arrays (time histories) pass through
            out.setdefault(key, value)
        if failures:
            idx = np.array(sorted(failures))
            for spec in self.outputs:
                if spec.name in out:
                    out[spec.name] = out[spec.name].copy()
                    out[spec.name][idx] = np.nan
        out.failures = failures
        return out

    def _evaluate(self, batch: dict[str, NDArray[np.float64]]) -> Mapping[str, NDArray[np.float64]]:
        raise NotImplementedError

    def warm_up(self) -> None:
        """Do the one-time preparation (precomputation, caches, compilation) now.

        Executors call it once per worker after building the model and before any timed
        evaluation, so recorded costs are steady-state costs. The default does nothing.
        """

    # -- reporting -----------------------------------------------------------------------
    def diagnostics(self, inputs: Mapping[str, float] | None = None) -> dict[str, Any]:
        """Model-specific facts at ``inputs`` (nominal values by default) for ``uq describe``."""
        return {}

    def describe(self, inputs: Mapping[str, float] | None = None) -> dict[str, Any]:
        return {
            "model": self.name,
            "options": self.get_options(),
            "inputs": [asdict(s) for s in self.inputs],
            "outputs": [asdict(s) for s in self.outputs],
            "diagnostics": self.diagnostics(inputs),
        }


def _json_default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return repr(value)
