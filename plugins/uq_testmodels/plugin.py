"""Registration of the analytic test models (entry point ``uqcore: testmodels``)."""

from __future__ import annotations

from collections.abc import Callable

import uqcore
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


@uqcore.hookimpl
def register_models(register: Callable[..., None]) -> None:
    """Register ishigami, jump, hopf and the analytic bifurcation models of onset.py."""
    register("ishigami", Ishigami)
    register("jump", Jump)
    register("hopf", HopfOscillator)
    for cls in (SubcriticalOnset, SupercriticalOnset, CurvedBoundary, Boundary4D, BendingOnset):
        register(cls.name, cls)
