"""Plugin discovery: entry points, registration, and "did you mean" lookups.

uqcore knows no model, sampler or surrogate by name. Every component, the built-in ones
included, arrives through a package's ``uqcore`` entry point whose module implements the
hooks of :mod:`uqcore.hookspecs`. A package that fails to import, or registers a class of
the wrong kind, gives one warning naming it, and everything else keeps working.

The environment variable ``UQCORE_PLUGINS`` chooses which entry points load: unset, all of
them; a comma-separated list of entry-point or package names, only those; empty, none (the
plugins registered in code with :meth:`PluginRegistry.add_plugin` still are).
"""

from __future__ import annotations

import difflib
import importlib.metadata
import os
import threading
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import pluggy

from uqcore import hookspecs
from uqcore.errors import PluginError, UnknownPluginError, UQInputError

ENTRY_POINT_GROUP = "uqcore"
ENV_VAR = "UQCORE_PLUGINS"
Kind = Literal["model", "sampler", "surrogate"]
KINDS: tuple[Kind, ...] = ("model", "sampler", "surrogate")

# The base class each kind must derive from, imported only when a component is checked
# (the plugin that registers it has imported it already).
_BASES: dict[Kind, tuple[str, str]] = {
    "model": ("uqcore.model", "Model"),
    "sampler": ("uqcore.sampler", "Sampler"),
    "surrogate": ("uqcore.surrogate", "Surrogate"),
}


@dataclass(frozen=True)
class PluginInfo:
    """One registered component."""

    name: str
    kind: Kind
    cls: type
    package: str

    def as_dict(self) -> dict[str, str]:
        return {
            "name": self.name,
            "kind": self.kind,
            "package": self.package,
            "class": f"{self.cls.__module__}.{self.cls.__qualname__}",
        }


def selected_plugins(environ: dict[str, str] | None = None) -> frozenset[str] | None:
    """The names listed in ``UQCORE_PLUGINS`` (None when it is unset: load every plugin)."""
    raw = (os.environ if environ is None else environ).get(ENV_VAR)
    if raw is None:
        return None
    return frozenset(name.strip() for name in raw.split(",") if name.strip())


class PluginRegistry:
    """All components registered by the loaded plugins, by kind and name."""

    def __init__(self) -> None:
        self.manager = pluggy.PluginManager(ENTRY_POINT_GROUP)
        self.manager.add_hookspecs(hookspecs)
        self._components: dict[Kind, dict[str, PluginInfo]] = {k: {} for k in KINDS}
        self.failures: dict[str, str] = {}
        self.skipped: list[str] = []  # entry points left out by UQCORE_PLUGINS

    # -- loading -----------------------------------------------------------------------
    def load_entry_points(self, only: frozenset[str] | None = None) -> None:
        """Import the ``uqcore`` entry points; warn once for each that fails.

        ``only``: the entry-point or package names to load (None: all). A listed name that
        no installed entry point has gives one warning naming the ones there are.
        """
        available: dict[str, str] = {}
        for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
            package = ep.dist.name if ep.dist is not None else ep.module
            available[ep.name] = package
            if only is not None and ep.name not in only and package not in only:
                self.skipped.append(ep.name)
                continue
            try:
                module = ep.load()
                self.add_plugin(module, package=package, name=ep.name)
            except Exception as exc:  # a broken third-party plugin must not break uqcore
                self.failures[ep.name] = f"{type(exc).__name__}: {exc}"
                warnings.warn(
                    f"uqcore plugin {ep.name!r} from package {package!r} failed to load "
                    f"and is skipped: {type(exc).__name__}: {exc}",
                    RuntimeWarning,
                    stacklevel=2,
                )
        unknown = sorted((only or frozenset()) - set(available) - set(available.values()))
        if unknown:
            known = ", ".join(sorted(available)) or "none"
            warnings.warn(
                f"{ENV_VAR} names no installed plugin {', '.join(map(repr, unknown))} "
                f"(installed entry points: {known})",
                RuntimeWarning,
                stacklevel=2,
            )

    def add_plugin(self, module: object, package: str, name: str | None = None) -> None:
        """Register one plugin object (a module or any object with hook implementations).

        Its hooks are called through pluggy's hook caller, restricted to this plugin. The
        plugin's components are added all together or, if one is of the wrong kind, not at
        all: :class:`~uqcore.errors.PluginError` names the plugin and the class.
        """
        if self.manager.is_registered(module):
            return
        plugin_name = self.manager.register(module, name=name)
        label = name or plugin_name or package
        others = [p for p in self.manager.get_plugins() if p is not module]
        pending: list[PluginInfo] = []
        try:
            for kind in KINDS:
                hook = self.manager.subset_hook_caller(f"register_{kind}s", others)
                hook(register=self._registrar(kind, package, label, pending))
        except BaseException:
            self.manager.unregister(module)
            raise
        for info in pending:
            existing = self._components[info.kind].get(info.name)
            if existing is not None and existing.cls is not info.cls:
                warnings.warn(
                    f"{info.kind} {info.name!r} from {package!r} replaces the one from "
                    f"{existing.package!r}",
                    RuntimeWarning,
                    stacklevel=3,
                )
            self._components[info.kind][info.name] = info

    @staticmethod
    def _registrar(
        kind: Kind, package: str, plugin: str, pending: list[PluginInfo]
    ) -> Callable[[str, type], None]:
        def register(name: str, cls: type) -> None:
            where = f"plugin {plugin!r} (package {package!r})"
            if not isinstance(name, str) or not name:
                raise PluginError(f"{where}: a {kind} needs a non-empty string name, got {name!r}")
            module, base_name = _BASES[kind]
            base = getattr(importlib.import_module(module), base_name)
            if not (isinstance(cls, type) and issubclass(cls, base)):
                what = cls.__qualname__ if isinstance(cls, type) else type(cls).__name__
                raise PluginError(
                    f"{where}: registers {kind} {name!r} as {what}, which is not a "
                    f"{module}.{base_name} subclass (derive it from {base_name})"
                )
            pending.append(PluginInfo(name, kind, cls, package))

        return register

    # -- lookup ------------------------------------------------------------------------
    def names(self, kind: Kind) -> list[str]:
        return sorted(self._components[kind])

    def all(self) -> list[PluginInfo]:
        return [self._components[k][n] for k in KINDS for n in self.names(k)]

    def get(self, kind: Kind, name: str) -> PluginInfo:
        try:
            return self._components[kind][name]
        except KeyError:
            pass
        known = self.names(kind)
        close = difflib.get_close_matches(name, known, n=3, cutoff=0.5)
        if close:
            fix = "did you mean " + " or ".join(repr(c) for c in close) + "?"
        else:
            fix = f"known {kind}s: {', '.join(known) or 'none'}; `uq plugins` lists them"
            if self.skipped:
                fix += f"; {ENV_VAR} leaves out {', '.join(self.skipped)}"
        raise UnknownPluginError(kind, f"no {kind} named {name!r}", fix)


_registry: PluginRegistry | None = None
_lock = threading.Lock()


def get_registry() -> PluginRegistry:
    """The process-wide registry, built on first use from the installed entry points.

    Only the entry points that ``UQCORE_PLUGINS`` selects are imported (all when unset).
    """
    global _registry
    with _lock:
        if _registry is None:
            registry = PluginRegistry()
            registry.load_entry_points(only=selected_plugins())
            _registry = registry
        return _registry


def reset_registry() -> None:
    """Forget the loaded plugins (tests use this after installing a package)."""
    global _registry
    with _lock:
        _registry = None


def create(kind: Kind, name: str, params: dict[str, Any] | None = None) -> Any:
    """Instantiate the component ``name`` of ``kind`` with ``params``.

    An unknown or mistyped parameter is reported as a :class:`UQInputError` naming it.
    """
    info = get_registry().get(kind, name)
    params = dict(params or {})
    try:
        return info.cls(**params)
    except TypeError as exc:
        text = str(exc)
        if "unexpected keyword argument" in text:
            bad = text.split("'")[1] if "'" in text else "?"
            import inspect

            accepted = [p for p in inspect.signature(info.cls).parameters]
            close = difflib.get_close_matches(bad, accepted, n=1)
            fix = f"did you mean {close[0]!r}?" if close else f"accepted: {', '.join(accepted)}"
            raise UQInputError(f"{kind}.{name}.{bad}", "unknown option", fix) from None
        raise
