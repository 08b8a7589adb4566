"""The region classifier: an L2-regularized logistic regression solved to its optimum.

scikit-learn's default solver (L-BFGS with ``tol = 1e-4``) stops a large-``C`` fit on
(nearly) separable region labels after a dozen iterations, far from the optimum: on the
2-D delta-wing study its decision values were off by up to 90 and the side of 55 to 118
of 200 Monte Carlo points changed with the tolerance, so a boundary, and the intervals
and designs built on it, depended on the machine's rounding and the library version.
Newton's method (``solver = "newton-cholesky"``) reaches the optimum to round-off in
about fifteen steps on these small problems, so the boundary is a property of the data.
"""

from __future__ import annotations

from sklearn.linear_model import LogisticRegression

__all__ = ["NEWTON_TOL", "logistic_classifier"]

#: Gradient tolerance of the Newton solve: the optimum to about round-off.
NEWTON_TOL = 1e-10


def logistic_classifier(C: float) -> LogisticRegression:
    """An unfitted logistic classifier with inverse regularization ``C``, solved exactly."""
    return LogisticRegression(C=float(C), solver="newton-cholesky", tol=NEWTON_TOL, max_iter=1000)
