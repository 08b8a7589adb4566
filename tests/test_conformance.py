"""uqcore.testing's conformance checks on every built-in plugin, one test per check."""

from __future__ import annotations

import pytest
from uq_deltawing.model import DeltaWingModel
from uq_samplers.boxmuller import BoxMullerMonteCarlo
from uq_samplers.ccd import CentralComposite
from uq_samplers.montecarlo import RandomMonteCarlo
from uq_samplers.points import Points
from uq_samplers.qmc import LatinHypercube, Sobol
from uq_surrogates.change_surface import ChangeSurface
from uq_surrogates.gp import GaussianProcess
from uq_surrogates.pce import PolynomialChaos
from uq_surrogates.quadratic import QuadraticResponseSurface
from uq_surrogates.single_index import SingleIndex
from uq_surrogates.two_region import TwoRegionQuadratic
from uq_testmodels.hopf import HopfOscillator
from uq_testmodels.ishigami import Ishigami
from uq_testmodels.jump import Jump
from uq_testmodels.onset import (
    BendingOnset,
    Boundary4D,
    CurvedBoundary,
    SubcriticalOnset,
    SupercriticalOnset,
)

from uqcore.plugins import get_registry
from uqcore.testing import (
    MODEL_CHECKS,
    SAMPLER_CHECKS,
    SURROGATE_CHECKS,
    default_parameters,
)

# the delta wing on a coarse lattice and a short march: a few seconds for all its checks
DELTA_WING = dict(n_chordwise=4, n_spanwise=4, sim_time=0.05)

MODELS = {
    "ishigami": Ishigami(),
    "jump": Jump(),
    "hopf": HopfOscillator(),
    **{
        cls.name: cls()
        for cls in (SubcriticalOnset, SupercriticalOnset, CurvedBoundary, Boundary4D, BendingOnset)
    },
    "delta-wing": DeltaWingModel(**DELTA_WING),
}
SAMPLERS = {
    "boxmuller": BoxMullerMonteCarlo(),
    "random": RandomMonteCarlo(),
    "lhs": LatinHypercube(),
    "sobol": Sobol(),
    "ccd": CentralComposite(),
    "points": Points([[1.6e-3, 3.3e9, 100.5, 0.0], [1.5e-3, 3.0e9, 100.2, 1.0]]),
}
SURROGATES = {
    "quadratic": QuadraticResponseSurface(),
    "two-region-quadratic": TwoRegionQuadratic(),
    "change-surface": ChangeSurface(),
    "pce": PolynomialChaos(degree=2),
    "gp": GaussianProcess(n_restarts_optimizer=0),
    "single-index": SingleIndex(),
}


def _cases(objects, checks, xfail=None):
    xfail = xfail or {}
    return [
        pytest.param(obj, check, id=f"{name}-{check.__name__}", marks=xfail.get((name, check), ()))
        for name, obj in objects.items()
        for check in checks
    ]


def test_every_registered_plugin_is_checked():
    registry = get_registry()
    builtin = {(i.kind, i.name) for i in registry.all() if i.package == "uqcore"}
    checked = (
        {("model", n) for n in MODELS}
        | {("sampler", n) for n in SAMPLERS}
        | {("surrogate", n) for n in SURROGATES}
    )
    assert builtin == checked
    for kind, objects in (("model", MODELS), ("sampler", SAMPLERS), ("surrogate", SURROGATES)):
        for name, obj in objects.items():
            assert type(obj) is registry.get(kind, name).cls


@pytest.mark.parametrize(
    ("model", "check"),
    _cases(MODELS, MODEL_CHECKS, {}),
)
def test_model_conforms(model, check):
    check(model)


@pytest.mark.parametrize(("sampler", "check"), _cases(SAMPLERS, SAMPLER_CHECKS))
def test_sampler_conforms(sampler, check):
    check(sampler, parameters=default_parameters())


@pytest.mark.parametrize(("surrogate", "check"), _cases(SURROGATES, SURROGATE_CHECKS))
def test_surrogate_conforms(surrogate, check):
    check(surrogate)
