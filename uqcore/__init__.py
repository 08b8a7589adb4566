"""uqcore: uncertainty quantification for expensive nonlinear simulations.

The spine of the framework. It knows no model, sampler or surrogate by name: they all
arrive as plugins (see :mod:`uqcore.hookspecs`).

>>> import uqcore
>>> model = uqcore.load_model("ishigami")
>>> model.evaluate({"x1": [0.0], "x2": [0.0], "x3": [0.0]})["y"]
array([0.])
"""

from __future__ import annotations

from typing import Any

import pluggy

from uqcore.cachedir import configure_environment as _configure_caches
from uqcore.errors import UQError, UQInputError
from uqcore.model import InputSpec, Model, ModelOutputs, OutputSpec
from uqcore.params import RandomParameter
from uqcore.sampler import Sampler
from uqcore.surrogate import Surrogate

_configure_caches()  # matplotlib's config and cache under UQCORE_CACHE_DIR

__version__ = "0.1.0"

hookimpl = pluggy.HookimplMarker("uqcore")
"""Marker for hook implementations in plugins: ``@uqcore.hookimpl``."""


def load_model(name: str, **options: Any) -> Model:
    """Instantiate the registered model ``name`` with its constructor ``options``."""
    from uqcore.plugins import create

    return create("model", name, options)


def load_sampler(name: str, **params: Any) -> Sampler:
    """Instantiate the registered sampler ``name``."""
    from uqcore.plugins import create

    return create("sampler", name, params)


def load_surrogate(name: str, **params: Any) -> Surrogate:
    """Instantiate the registered surrogate ``name`` (a scikit-learn regressor)."""
    from uqcore.plugins import create

    return create("surrogate", name, params)


__all__ = [
    "InputSpec",
    "Model",
    "ModelOutputs",
    "OutputSpec",
    "RandomParameter",
    "Sampler",
    "Surrogate",
    "UQError",
    "UQInputError",
    "__version__",
    "hookimpl",
    "load_model",
    "load_sampler",
    "load_surrogate",
]
