"""uqcore: uncertainty quantification for expensive nonlinear simulations.

The spine of the framework. It knows no model, sampler or surrogate by name: they all
arrive as plugins (see :mod:`uqcore.hookspecs`).

>>> import uqcore
>>> model = uqcore.load_model("ishigami")
>>> model.evaluate({"x1": [0.0], "x2": [0.0], "x3": [0.0]})["y"]
array([0.])

The interface classes (``Model``, ``Sampler``, ``Surrogate``, ...) are imported on first
use, so that ``import uqcore`` (and ``uq --help``) does not pay for scipy and scikit-learn.
"""

from __future__ import annotations

import importlib
import importlib.metadata
from typing import TYPE_CHECKING, Any

import pluggy

from uqcore.cachedir import configure_environment as _configure_caches
from uqcore.errors import UQError, UQInputError

_configure_caches()  # matplotlib's config and cache under UQCORE_CACHE_DIR

if TYPE_CHECKING:
    from uqcore.model import InputSpec, Model, ModelOutputs, OutputSpec
    from uqcore.params import RandomParameter
    from uqcore.sampler import Sampler
    from uqcore.surrogate import Surrogate

try:
    __version__ = importlib.metadata.version("uqcore")  # the one number is in pyproject.toml
except importlib.metadata.PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"

hookimpl = pluggy.HookimplMarker("uqcore")
"""Marker for hook implementations in plugins: ``@uqcore.hookimpl``."""

_LAZY = {
    "InputSpec": "uqcore.model",
    "Model": "uqcore.model",
    "ModelOutputs": "uqcore.model",
    "OutputSpec": "uqcore.model",
    "RandomParameter": "uqcore.params",
    "Sampler": "uqcore.sampler",
    "Surrogate": "uqcore.surrogate",
}


def __getattr__(name: str) -> Any:
    """Import an interface class on first access (PEP 562)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'uqcore' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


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
