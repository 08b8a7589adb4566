"""The Surrogate interface: scikit-learn regressors that save and load as JSON.

Surrogates follow the scikit-learn estimator API (``fit(X, y)`` returns self,
``predict(X)``, parameters set in ``__init__`` only, learned attributes end in ``_``) so
they work with ``cross_val_score`` and pipelines. ``X`` has one column per random
parameter in physical units; surrogates rescale internally.

Persistence is JSON, never pickle: :meth:`Surrogate.to_dict` stores the surrogate's
*registry name*, the constructor parameters and the learned state; subclasses whose state
is not plain arrays and numbers override :meth:`_get_state` / :meth:`_set_state`.

Loading is safe on untrusted files: :meth:`Surrogate.from_dict` only ever constructs a
surrogate registered under the name the file gives (nested ones too) and decodes only
data (numbers, strings, booleans, None, lists, tables and numeric arrays). It never imports
a module or calls anything a file names; anything else is a one-line
:class:`~uqcore.errors.UQInputError`.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, RegressorMixin

from uqcore.errors import UQInputError, plural


class Surrogate(RegressorMixin, BaseEstimator):
    """Base class of every surrogate plugin."""

    # -- parameter checks --------------------------------------------------------------
    def check_params(self) -> None:
        """Check the constructor parameters alone (no data): types, ranges, choices.

        Raises :class:`~uqcore.errors.UQInputError` naming ``surrogate.<param>``. A study
        calls it when it is read, before any computing; ``fit`` calls it too. Subclasses
        override it with the helpers of :mod:`uqcore.options`; the default accepts all.
        """

    # -- size checks -------------------------------------------------------------------
    def n_coefficients(self, n_features: int) -> int:
        """Fewest training points this surrogate can be fitted with for ``n_features``."""
        return 1

    def _check_training_size(self, X: NDArray[np.float64]) -> None:
        needed = self.n_coefficients(X.shape[1])
        if X.shape[0] < needed:
            raise UQInputError(
                "design",
                f"{type(self).__name__} has {plural(needed, 'coefficient')} but only "
                f"{plural(X.shape[0], 'training point')} "
                + ("was" if X.shape[0] == 1 else "were")
                + " given",
                f"use at least {plural(needed, 'training point')}",
            )

    # -- diagnostics -------------------------------------------------------------------
    def cross_validation_error(
        self, X: ArrayLike, y: ArrayLike, folds: int | None = None
    ) -> dict[str, Any]:
        """Leave-one-out (``folds=None``) or k-fold root-mean-square prediction error.

        Each fold refits a clone; the fitted estimator itself is not changed.
        """
        from sklearn.base import clone
        from sklearn.model_selection import KFold, LeaveOneOut

        X = np.asarray(X, dtype=float)
        y = np.asarray(y, dtype=float)
        splitter = (
            LeaveOneOut() if folds is None else KFold(n_splits=folds, shuffle=True, random_state=0)
        )
        errors = []
        for train, test in splitter.split(X):
            try:
                model = clone(self).fit(X[train], y[train])
            except UQInputError:
                continue  # too few points left in a fold for this surrogate
            errors.append(model.predict(X[test]) - y[test])
        if not errors:
            return {
                "scheme": "loo" if folds is None else f"{folds}-fold",
                "rmse": float("nan"),
                "n_folds": 0,
            }
        err = np.concatenate(errors)
        return {
            "scheme": "loo" if folds is None else f"{folds}-fold",
            "rmse": float(np.sqrt(np.mean(err**2))),
            "n_folds": len(errors),
        }

    def regime_statistics(self, X: ArrayLike) -> dict[str, Any] | None:
        """For surrogates with regions (two-region RSM): per-region probability and moments.

        Returns None for single-region surrogates.
        """
        return None

    # -- adaptive design and the surrogate's own error ------------------------------------
    def suggest(
        self,
        X: ArrayLike,
        y: ArrayLike,
        candidates: ArrayLike,
        n: int = 1,
        levels: ArrayLike | None = None,
    ) -> NDArray[np.int64]:
        """Indices of the ``n`` candidates to run the full model at next.

        Fits the surrogate to ``(X, y)`` first (afterwards it is fitted as by
        ``fit(X, y)``). ``candidates`` are Monte Carlo samples of the inputs, so counts of
        candidates are input probability; ``levels`` are the output levels ``L`` of the
        exceedance probabilities ``P(y > L)`` the study asks for (surrogates may ignore
        them). The default is space-filling: greedy maximin distance to ``X`` and earlier
        picks, in coordinates standardized by the candidates. Subclasses override it to
        place runs where their statistics are least certain.
        """
        from uqcore.design_criteria import check_batch, maximin_indices

        self.fit(X, y)
        return maximin_indices(X, candidates, check_batch(n))

    def statistic_intervals(
        self,
        X: ArrayLike,
        y: ArrayLike,
        X_mc: ArrayLike,
        levels: ArrayLike = (),
        confidence: float = 0.95,
    ) -> dict[str, Any]:
        """Intervals for the mean, std and ``P(y > L)`` of the surrogate over ``X_mc``.

        ``(X, y)`` is the training data the surrogate was fitted to (it is not changed).
        The default is the jackknife: leave-one-out refits of a clone give the variance of
        each statistic, plus the Monte Carlo variance of ``X_mc``; the interval is the
        estimate +- ``z`` standard deviations. Returns ``{"confidence", "method", "mean":
        {"estimate", "interval"}, "std": {...}, "exceedance": [{"level", "estimate",
        "interval"}, ...]}``.
        """
        from sklearn.base import clone

        from uqcore import surrogate_error as se

        Xa, ya, X_mca, level_list, z = se.interval_inputs(X, y, X_mc, levels, confidence)
        f = self.predict(X_mca)
        estimate = se.statistics_vector(f, level_list)
        replicates = []
        for i in range(len(ya)):
            keep = np.arange(len(ya)) != i
            try:
                model = clone(self).fit(Xa[keep], ya[keep])
            except UQInputError:
                continue  # too few points left for this surrogate
            replicates.append(se.statistics_vector(model.predict(X_mca), level_list))
        variance = se.jackknife_variance(np.array(replicates))
        sd = np.sqrt(variance + se.monte_carlo_sd(f, level_list) ** 2)
        return se.report(
            estimate, estimate - z * sd, estimate + z * sd, level_list, confidence, "jackknife"
        )

    # -- persistence -------------------------------------------------------------------
    def _get_state(self) -> dict[str, Any]:
        return {k: v for k, v in vars(self).items() if k.endswith("_") and not k.startswith("_")}

    def _set_state(self, state: dict[str, Any]) -> None:
        for key, value in state.items():
            setattr(self, key, value)

    def to_dict(self) -> dict[str, Any]:
        """The surrogate as JSON-ready data: registry name, parameters, learned state."""
        return {
            "format": FORMAT,
            "surrogate": registered_name(type(self)),
            "params": _encode(self.get_params(deep=False)),
            "state": _encode(self._get_state()),
        }

    @classmethod
    def from_dict(cls, data: Any) -> Surrogate:
        """Rebuild a surrogate saved by :meth:`to_dict`, constructing only registered ones.

        Raises :class:`~uqcore.errors.UQInputError` for anything that is not a surrogate
        file: an unregistered name, a ``"class"`` that is no registered class, a value that
        is not data, an array of a non-numeric dtype or a wrong shape, nesting deeper than
        :data:`MAX_DEPTH`.
        """
        return _build(data, "surrogate", 0)

    def save(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=1))

    @classmethod
    def load(cls, path: str | Path) -> Surrogate:
        """Read a surrogate file written by :meth:`save` (see :meth:`from_dict`)."""
        path = Path(path)
        try:
            if path.stat().st_size > MAX_FILE_BYTES:
                raise UQInputError(
                    "surrogate file",
                    f"{path.name} is larger than {MAX_FILE_BYTES // 2**20} MiB",
                    "load a file written by Surrogate.save",
                )
            text = path.read_text(encoding="utf-8")
            data = json.loads(text)
        except FileNotFoundError:
            raise UQInputError(
                "surrogate file", f"{str(path)!r} not found", "check the path"
            ) from None
        except UnicodeDecodeError:
            raise UQInputError(
                "surrogate file", f"{path.name} is not UTF-8 text", "load a file written by save"
            ) from None
        except RecursionError:
            raise UQInputError(
                "surrogate file", f"{path.name} is nested too deeply", "load a file written by save"
            ) from None
        except json.JSONDecodeError as exc:
            raise UQInputError(
                "surrogate file",
                f"{path.name} is not valid JSON: {exc}",
                "load a file written by save",
            ) from None
        return cls.from_dict(data)


# -- the file format ----------------------------------------------------------------------
FORMAT = "uqcore-surrogate/1"
#: Deepest nesting of tables and lists a surrogate file may have.
MAX_DEPTH = 64
#: Most elements one stored array may have.
MAX_ARRAY_ELEMENTS = 10**8
#: Largest surrogate file :meth:`Surrogate.load` reads.
MAX_FILE_BYTES = 1 << 30
#: The dtypes a stored array may have: numbers and booleans, nothing that holds objects.
ARRAY_DTYPES = frozenset(
    {"float64", "float32", "float16", "int64", "int32", "int16", "int8", "uint8", "bool",
     "uint16", "uint32", "uint64", "complex128"}
)  # fmt: skip
_STATE_KEY = re.compile(r"[A-Za-z][A-Za-z0-9_]*_")
_RESAVE = "re-save it with this version of uqcore (Surrogate.save) or name a registered surrogate"


def _surrogate_infos() -> list[Any]:
    from uqcore.plugins import get_registry

    registry = get_registry()
    return [registry.get("surrogate", name) for name in registry.names("surrogate")]


def registered_name(cls: type) -> str:
    """The registry name of the surrogate class ``cls``; an input error if it has none."""
    for info in _surrogate_infos():
        if info.cls is cls:
            return info.name
    raise UQInputError(
        "surrogate",
        f"{cls.__qualname__} is not a registered surrogate, so it cannot be saved by name",
        "register it through a plugin's register_surrogates hook",
    )


def _registered_class(data: dict[str, Any], where: str) -> type:
    """The registered class a surrogate entry names, looked up, never imported."""
    from uqcore.errors import UnknownPluginError
    from uqcore.plugins import get_registry

    if "surrogate" in data:
        name = data["surrogate"]
        if not isinstance(name, str):
            raise UQInputError(f"{where}.surrogate", f"must be a name, got {name!r}", _RESAVE)
        try:
            cls = get_registry().get("surrogate", name).cls
        except UnknownPluginError as exc:
            raise UQInputError(f"{where}.surrogate", exc.problem, exc.fix) from None
    elif "class" in data:  # files of uqcore <= 0.x: "module:Qualname" of a built-in class
        old = data["class"]
        matches = [
            info.cls
            for info in _surrogate_infos()
            if isinstance(old, str) and old == f"{info.cls.__module__}:{info.cls.__qualname__}"
        ]
        if not matches:
            raise UQInputError(
                f"{where}.class", f"{old!r} is not a registered surrogate class", _RESAVE
            )
        cls = matches[0]
    else:
        raise UQInputError(where, "names no surrogate", _RESAVE)
    if not (isinstance(cls, type) and issubclass(cls, Surrogate)):
        raise UQInputError(f"{where}.surrogate", "is registered but is not a Surrogate", _RESAVE)
    return cls


def _build(data: Any, where: str, depth: int) -> Surrogate:
    if not isinstance(data, dict):
        raise UQInputError(where, f"must be a table, got {type(data).__name__}", _RESAVE)
    unknown = set(data) - {"format", "surrogate", "class", "params", "state"}
    if unknown:
        raise UQInputError(where, f"unknown keys {sorted(unknown)}", _RESAVE)
    if data.get("format", FORMAT) != FORMAT:
        raise UQInputError(f"{where}.format", f"unknown format {data['format']!r}", _RESAVE)
    cls = _registered_class(data, where)
    params = _decode(data.get("params", {}), f"{where}.params", depth + 1)
    state = _decode(data.get("state", {}), f"{where}.state", depth + 1)
    if not isinstance(params, dict) or not isinstance(state, dict):
        raise UQInputError(where, "params and state must be tables", _RESAVE)
    for key in state:
        if not _STATE_KEY.fullmatch(key):
            raise UQInputError(
                f"{where}.state.{key}", "is not a learned attribute (name ending in _)", _RESAVE
            )
    try:
        obj = cls(**params)
    except TypeError as exc:
        raise UQInputError(f"{where}.params", f"not accepted: {exc}", _RESAVE) from None
    try:
        obj._set_state(state)
    except (AttributeError, KeyError, TypeError, ValueError) as exc:
        raise UQInputError(f"{where}.state", f"not accepted: {exc}", _RESAVE) from None
    return obj


def _encode(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return {
            "__ndarray__": value.tolist(),
            "dtype": str(value.dtype),
            "shape": list(value.shape),
        }
    if isinstance(value, Surrogate):
        return {"__surrogate__": value.to_dict()}
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {str(k): _encode(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_encode(v) for v in value]
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise TypeError(f"cannot store {type(value).__name__} as JSON; override _get_state")


def _decode_array(value: dict[str, Any], where: str) -> np.ndarray:
    if set(value) != {"__ndarray__", "dtype", "shape"}:
        raise UQInputError(where, "an array needs exactly __ndarray__, dtype and shape", _RESAVE)
    dtype, shape = value["dtype"], value["shape"]
    if not isinstance(dtype, str) or dtype not in ARRAY_DTYPES:
        raise UQInputError(
            f"{where}.dtype",
            f"{dtype!r} is not a numeric dtype",
            f"use one of {sorted(ARRAY_DTYPES)}",
        )
    if not (
        isinstance(shape, list)
        and len(shape) <= 32
        and all(isinstance(n, int) and not isinstance(n, bool) and n >= 0 for n in shape)
    ):
        raise UQInputError(f"{where}.shape", f"{shape!r} is not a shape", _RESAVE)
    size = math.prod(shape)
    if size > MAX_ARRAY_ELEMENTS:
        raise UQInputError(
            f"{where}.shape", f"{size} elements is more than {MAX_ARRAY_ELEMENTS}", _RESAVE
        )
    _check_numbers(value["__ndarray__"], where, 0)
    try:
        array = np.asarray(value["__ndarray__"], dtype=dtype)
        if array.size != size:
            raise ValueError
        return array.reshape(shape)
    except (ValueError, TypeError, OverflowError):
        raise UQInputError(
            where, f"the values do not form a {dtype} array of shape {shape}", _RESAVE
        ) from None


def _check_numbers(value: Any, where: str, depth: int) -> None:
    if depth > 32:
        raise UQInputError(where, "array nested too deeply", _RESAVE)
    if isinstance(value, list):
        for v in value:
            _check_numbers(v, where, depth + 1)
    elif not isinstance(value, (int, float, bool)):
        raise UQInputError(where, f"array holds {type(value).__name__}, not numbers", _RESAVE)


def _decode(value: Any, where: str = "surrogate", depth: int = 0) -> Any:
    """Decode stored data: only JSON values, numeric arrays and registered surrogates."""
    if depth > MAX_DEPTH:
        raise UQInputError(where, f"nested deeper than {MAX_DEPTH} levels", _RESAVE)
    if isinstance(value, dict):
        if "__ndarray__" in value:
            return _decode_array(value, where)
        if "__surrogate__" in value:
            if len(value) != 1:
                raise UQInputError(where, "a nested surrogate has one key, __surrogate__", _RESAVE)
            return _build(value["__surrogate__"], f"{where}.__surrogate__", depth + 1)
        out = {}
        for k, v in value.items():
            if not isinstance(k, str) or k.startswith("__"):
                raise UQInputError(f"{where}.{k}", "is not a data key", _RESAVE)
            out[k] = _decode(v, f"{where}.{k}", depth + 1)
        return out
    if isinstance(value, list):
        return [_decode(v, f"{where}[{i}]", depth + 1) for i, v in enumerate(value)]
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise UQInputError(where, f"{type(value).__name__} is not data", _RESAVE)
