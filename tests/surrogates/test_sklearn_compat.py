"""scikit-learn estimator checks on every surrogate.

Expected failures, by design: the surrogates refuse to fit with fewer training points
than coefficients (an informative UQInputError, a ValueError), and several checks fit a
quadratic or a degree-2 expansion in 5-30 features on 10-56 samples. The degree-1
instances (d + 1 coefficients) show that these are the only failures of the one-region
surrogates. The paper's two-region quadratic also refuses, by design, more than two inputs
(its boundary is a change point or a change line) and inputs that are not positive (the change
line is ``x~ y~ = a^2`` in inputs over their means); the change surface with a classifier
boundary takes any number of inputs of any sign and fails only the too-few-points checks.
"""

from __future__ import annotations

import pytest
from sklearn.utils.estimator_checks import parametrize_with_checks
from uq_surrogates.change_surface import ChangeSurface
from uq_surrogates.gp import GaussianProcess
from uq_surrogates.pce import PolynomialChaos
from uq_surrogates.quadratic import QuadraticResponseSurface
from uq_surrogates.single_index import SingleIndex
from uq_surrogates.two_region import TwoRegionQuadratic

TOO_FEW_POINTS = "refuses fewer training points than coefficients (by design)"
UNDERDETERMINED = {
    "check_estimators_dtypes": TOO_FEW_POINTS,
    "check_dtype_object": TOO_FEW_POINTS,
    "check_regressors_no_decision_function": TOO_FEW_POINTS,
    "check_regressors_int": TOO_FEW_POINTS,
}


TWO_INPUTS_AT_MOST = "refuses 3 or more inputs (a change point or change line, by design)"
POSITIVE_INPUTS = "refuses inputs that are not positive (the change line x~ y~ = a^2, by design)"
TWO_REGION = {
    **UNDERDETERMINED,
    "check_n_features_in_after_fitting": TOO_FEW_POINTS,
    "check_estimators_nan_inf": TOO_FEW_POINTS,
    **dict.fromkeys(
        ["check_fit_score_takes_y", "check_dont_overwrite_parameters",
         "check_pipeline_consistency", "check_estimators_pickle",
         "check_f_contiguous_array_estimator", "check_regressors_train",
         "check_regressor_data_not_an_array", "check_supervised_y_2d",
         "check_methods_sample_order_invariance", "check_methods_subset_invariance",
         "check_dict_unchanged", "check_fit2d_predict1d"],
        TWO_INPUTS_AT_MOST,
    ),
    **dict.fromkeys(
        ["check_estimators_overwrite_params", "check_estimators_fit_returns_self",
         "check_readonly_memmap_input", "check_positive_only_tag_during_fit"],
        POSITIVE_INPUTS,
    ),
}  # fmt: skip


SINGLE_INDEX = {
    # the knots of G sit at quantiles of the training scores, which a repeated point moves
    # and a weight does not
    "check_sample_weight_equivalence_on_dense_data": "knots at the runs' quantiles (by design)",
}


def expected_failures(estimator):
    if isinstance(estimator, TwoRegionQuadratic):
        return TWO_REGION
    if isinstance(estimator, ChangeSurface):
        return {
            **UNDERDETERMINED,
            "check_n_features_in_after_fitting": TOO_FEW_POINTS,
            "check_estimators_nan_inf": TOO_FEW_POINTS,
        }
    if isinstance(estimator, SingleIndex):
        return SINGLE_INDEX
    if estimator.degree == 1:  # d + 1 coefficients: only the 30-feature, 27-sample check
        return {"check_sample_weight_equivalence_on_dense_data": TOO_FEW_POINTS}
    failures = dict(UNDERDETERMINED)
    if isinstance(estimator, QuadraticResponseSurface):
        failures["check_all_zero_sample_weights_error"] = TOO_FEW_POINTS
        failures["check_sample_weight_equivalence_on_dense_data"] = TOO_FEW_POINTS
    return failures


@parametrize_with_checks(
    [
        QuadraticResponseSurface(),
        QuadraticResponseSurface(degree=1),
        PolynomialChaos(degree=2),
        PolynomialChaos(degree=1),
        TwoRegionQuadratic(),
        ChangeSurface(boundary="classifier"),
        SingleIndex(),
    ],
    expected_failed_checks=expected_failures,
)
def test_sklearn_compatible(estimator, check):
    check(estimator)


@pytest.mark.slow
@parametrize_with_checks([GaussianProcess(n_restarts_optimizer=0)])
def test_sklearn_compatible_gp(estimator, check):
    """About two minutes on two cores: kept out of the default run."""
    check(estimator)
