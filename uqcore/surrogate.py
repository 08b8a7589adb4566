"""The Surrogate interface: scikit-learn regressors that save and load as JSON.

Surrogates follow the scikit-learn estimator API (``fit(X, y)`` returns self,
``predict(X)``, parameters set in ``__init__`` only, learned attributes end in ``_``) so
they work with ``cross_val_score`` and pipelines. ``X`` has one column per random
parameter in physical units; surrogates rescale internally.

Persistence is JSON, never pickle: :meth:`Surrogate.to_dict` stores the class, the
constructor parameters and the learned state; subclasses whose state is not plain arrays
and numbers override :meth:`_get_state` / :meth:`_set_state`.
"""

from __future__ import annotations

import importlib
import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, RegressorMixin

from uqcore.errors import UQInputError


class Surrogate(RegressorMixin, BaseEstimator):
    """Base class of every surrogate plugin."""

    # -- size checks -------------------------------------------------------------------
    def n_coefficients(self, n_features: int) -> int:
        """Fewest training points this surrogate can be fitted with for ``n_features``."""
        return 1

    def _check_training_size(self, X: NDArray[np.float64]) -> None:
        needed = self.n_coefficients(X.shape[1])
        if X.shape[0] < needed:
            raise UQInputError(
                "design",
                f"{type(self).__name__} has {needed} coefficients but only {X.shape[0]} "
                "training points were given",
                f"use at least {needed} training points",
            )

    # -- diagnostics -------------------------------------------------------------------
    def cross_validation_error(
        self, X: ArrayLike, y: ArrayLike, folds: int | None = None
    ) -> dict[str, float]:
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
        return {
            "class": f"{type(self).__module__}:{type(self).__qualname__}",
            "params": _encode(self.get_params(deep=False)),
            "state": _encode(self._get_state()),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Surrogate:
        module, _, qualname = data["class"].partition(":")
        target = importlib.import_module(module)
        for part in qualname.split("."):
            target = getattr(target, part)
        obj = target(**_decode(data["params"]))
        obj._set_state(_decode(data["state"]))
        return obj

    def save(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=1))

    @classmethod
    def load(cls, path: str | Path) -> Surrogate:
        return cls.from_dict(json.loads(Path(path).read_text()))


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


def _decode(value: Any) -> Any:
    if isinstance(value, dict):
        if "__ndarray__" in value:
            return np.asarray(value["__ndarray__"], dtype=value["dtype"]).reshape(value["shape"])
        if "__surrogate__" in value:
            return Surrogate.from_dict(value["__surrogate__"])
        return {k: _decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_decode(v) for v in value]
    return value
