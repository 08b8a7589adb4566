"""Registration of the uq_surrogates plugin: response surfaces, polynomial chaos, GP."""

from __future__ import annotations

import uqcore
from uq_surrogates.change_surface import ChangeSurface
from uq_surrogates.gp import GaussianProcess
from uq_surrogates.pce import PolynomialChaos
from uq_surrogates.quadratic import QuadraticResponseSurface
from uq_surrogates.single_index import SingleIndex
from uq_surrogates.two_region import TwoRegionQuadratic


@uqcore.hookimpl
def register_surrogates(register):
    """Register the built-in surrogates under their study-file names."""
    register("quadratic", QuadraticResponseSurface)
    register("two-region-quadratic", TwoRegionQuadratic)
    register("change-surface", ChangeSurface)
    register("pce", PolynomialChaos)
    register("gp", GaussianProcess)
    register("single-index", SingleIndex)
