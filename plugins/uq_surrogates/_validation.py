"""Input checks shared by the surrogate plugins (scikit-learn validation plus uqcore errors)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.utils.validation import check_is_fitted, validate_data

from uqcore.errors import UQInputError
from uqcore.options import as_bool, as_float, as_int, as_optional


def check_fit_data(
    estimator, X: ArrayLike, y: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validate training data, set ``n_features_in_`` and refuse too small designs.

    The refusal names both numbers (coefficients and training points); its message also
    says ``n_samples = N`` so that scikit-learn's estimator checks recognize it.
    """
    X, y = validate_data(estimator, X, y, y_numeric=True, dtype=np.float64)
    needed = getattr(estimator, "_provisional_minimum", None)  # a fit inside suggest only
    check_size(estimator, X.shape[0], needed or estimator.n_coefficients(X.shape[1]))
    return X, np.asarray(y, dtype=float)


def check_size(estimator, n_points: int, needed: int, field: str = "design") -> None:
    """Raise :class:`UQInputError` when ``n_points < needed``."""
    if n_points < needed:
        raise UQInputError(
            field,
            f"{type(estimator).__name__} has {needed} coefficients but only {n_points} "
            f"training points were given (n_samples = {n_points})",
            f"use at least {needed} training points",
        )


def check_predict_data(estimator, X: ArrayLike) -> NDArray[np.float64]:
    """Validate prediction inputs against the fitted estimator."""
    check_is_fitted(estimator, "n_features_in_")
    return validate_data(estimator, X, reset=False, dtype=np.float64)


def check_region_params(estimator) -> None:
    """The parameters every two-region surrogate shares (checked before any data)."""
    as_optional(estimator.threshold, as_float, "surrogate.threshold")
    as_float(
        estimator.threshold_fraction, "surrogate.threshold_fraction", low=0.0, high=1.0,
        low_open=True,
    )  # fmt: skip
    as_float(estimator.anchor_weight, "surrogate.anchor_weight", low=0.0)
    as_bool(estimator.anchor_region2, "surrogate.anchor_region2")
    as_int(estimator.n_grid, "surrogate.n_grid", low=2, high=10_000)
