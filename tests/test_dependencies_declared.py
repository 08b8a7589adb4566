"""Every distribution the shipped code imports is declared in ``pyproject.toml``.

A fresh ``pip install .`` (no extras) must run the README's main command: an import of a
package that only the test or docs extras pull in (as ``click`` once was) fails here, not
on a new user's machine. Imports inside a ``try`` that catches ``ImportError``, or in a
function of an executor documented as needing an extra, must name a distribution of that
extra.
"""

from __future__ import annotations

import ast
import importlib.metadata as md
import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = [ROOT / "uqcore", *sorted((ROOT / "plugins").glob("uq_*"))]
OWN = {"uqcore", *(p.name for p in SHIPPED)}
# Imports that need an optional extra, by module: the extra's name.
OPTIONAL = {"dask": "dask", "distributed": "dask"}


def _canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _requirement_name(requirement: str) -> str:
    return _canonical(re.split(r"[\s\[<>=!~;]", requirement, maxsplit=1)[0])


def _declared() -> tuple[set[str], dict[str, set[str]]]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    runtime = {_requirement_name(r) for r in project["dependencies"]}
    extras = {
        extra: {_requirement_name(r) for r in reqs}
        for extra, reqs in project.get("optional-dependencies", {}).items()
    }
    return runtime, extras


def _imported_modules() -> dict[str, list[str]]:
    """Top-level module name -> the files (relative) that import it."""
    found: dict[str, list[str]] = {}
    for package in SHIPPED:
        for path in package.rglob("*.py"):
            tree = ast.parse(path.read_text(), filename=str(path))
            for node in ast.walk(tree):
                if isinstance(node, ast.Import):
                    names = [alias.name for alias in node.names]
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    names = [node.module]
                else:
                    continue
                for name in names:
                    top = name.split(".")[0]
                    if top in sys.stdlib_module_names or top in OWN or top == "__future__":
                        continue
                    found.setdefault(top, []).append(str(path.relative_to(ROOT)))
    return found


def test_every_imported_distribution_is_declared() -> None:
    runtime, extras = _declared()
    distributions = md.packages_distributions()
    problems = []
    for module, files in sorted(_imported_modules().items()):
        dists = {_canonical(d) for d in distributions.get(module, [])}
        assert dists, f"{module} (imported by {files[0]}) is not installed at all"
        if module in OPTIONAL:
            if not dists & extras.get(OPTIONAL[module], set()):
                problems.append(f"{module}: not in the [{OPTIONAL[module]}] extra")
        elif not dists & runtime:
            problems.append(f"{module} ({', '.join(sorted(dists))}), imported by {files[0]}")
    assert not problems, "undeclared runtime imports: " + "; ".join(problems)


def test_the_check_sees_a_nested_import() -> None:
    """The scan must find function-level imports, where optional packages hide."""
    modules = _imported_modules()
    assert "chaospy" in modules  # imported inside functions of the PCE surrogate
    assert "dask" in modules  # imported inside the Dask executor
