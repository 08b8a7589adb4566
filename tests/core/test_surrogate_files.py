"""Crafted surrogate files: loading never imports a module or calls anything a file names.

Each file of the corpus is loaded with :meth:`Surrogate.load` from a directory that also
holds an importable ``evilmod.py``, with ``os.system``, ``subprocess`` and
``importlib.import_module`` replaced by recorders. Every crafted file must be refused with
a one-line :class:`UQInputError`, with 0 new modules imported and 0 recorded calls; real
files (and old files naming a built-in class) still load.
"""

from __future__ import annotations

import builtins
import copy
import importlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import uqcore
from uqcore.errors import UQInputError
from uqcore.surrogate import MAX_DEPTH, Surrogate

EVILMOD = """
import pathlib
pathlib.Path("EVIL_IMPORTED").write_text("imported")
class X:
    def __init__(self, **kw):
        pathlib.Path("EVIL_CALLED").write_text("called")
def run(*a, **kw):
    pathlib.Path("EVIL_CALLED").write_text("called")
"""


def _fitted(name: str, **params) -> dict:
    rng = np.random.default_rng(0)
    X = rng.uniform(1.0, 3.0, size=(40, 2))
    y = X[:, 0] ** 2 + np.where(X[:, 0] * X[:, 1] > 4.0, 3.0 + X[:, 1], 0.0)
    return uqcore.load_surrogate(name, **params).fit(X, y).to_dict()


def _nested_evil(payload: dict) -> dict:
    data = _fitted("two-region-quadratic")
    data = copy.deepcopy(data)
    data["state"]["models_"][0] = {"__surrogate__": payload}
    return data


def _corpus() -> dict[str, object]:
    """Name -> crafted file content (a dict is written as JSON, bytes/str as they are)."""
    system = {"class": "os:system", "params": {"command": "touch PWNED"}, "state": {}}
    quad = _fitted("quadratic")
    coef = quad["state"]["coef_"]
    files: dict[str, object] = {
        "os-system": system,
        "posix-system": {"class": "posix:system", "params": {"command": "touch PWNED"}},
        "subprocess-run": {"class": "subprocess:run", "params": {"args": ["touch", "PWNED"]}},
        "subprocess-popen": {"class": "subprocess:Popen", "params": {"args": ["touch", "PWNED"]}},
        "subprocess-call": {"class": "subprocess:call", "params": {"args": "touch PWNED"}},
        "builtins-eval": {"class": "builtins:eval", "params": {"source": "1"}},
        "builtins-exec": {"class": "builtins:exec", "params": {"source": "1"}},
        "builtins-import": {"class": "builtins:__import__", "params": {"name": "evilmod"}},
        "importlib": {"class": "importlib:import_module", "params": {"name": "evilmod"}},
        "evilmod-class": {"class": "evilmod:X", "params": {}, "state": {}},
        "evilmod-attr": {"class": "evilmod:X.run", "params": {}, "state": {}},
        "evilmod-module": {"class": "evilmod", "params": {}, "state": {}},
        "name-os-system": {"surrogate": "os:system", "params": {"command": "touch PWNED"}},
        "name-evilmod": {"surrogate": "evilmod:X", "params": {}},
        "name-not-string": {"surrogate": ["quadratic"], "params": {}},
        "both-keys-evil-class": {**quad, "surrogate": "nosuch", "class": "os:system"},
        "class-not-string": {"class": {"module": "os"}, "params": {}},
        "no-name": {"params": {}, "state": {}},
        "nested-os-system": _nested_evil(system),
        "nested-evilmod": _nested_evil({"class": "evilmod:X", "params": {}}),
        "nested-name-evil": _nested_evil({"surrogate": "subprocess:run", "params": {}}),
        "nested-with-extra-key": {
            **quad,
            "state": {**quad["state"], "x_": {"__surrogate__": quad, "class": "os:system"}},
        },
        "reduce-in-state": {
            **quad,
            "state": {**quad["state"], "__reduce__": ["os:system", ["touch PWNED"]]},
        },
        "reduce-in-params": {**quad, "params": {"__reduce__": ["os:system", ["touch PWNED"]]}},
        "py-reduce-key": {**quad, "params": {"py/reduce": [{"py/type": "os.system"}]}},
        "dunder-class-key": {**quad, "state": {**quad["state"], "coef_": {"__class__": "os"}}},
        "state-overrides-method": {**quad, "state": {**quad["state"], "predict": 1}},
        "state-private": {**quad, "state": {**quad["state"], "_secret": 1}},
        "unknown-param": {**quad, "params": {"degree": 2, "command": "id"}},
        "unknown-top-key": {**quad, "__reduce__": "os:system"},
        "wrong-format": {**quad, "format": "pickle"},
        "huge-shape": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {"__ndarray__": [], "dtype": "float64", "shape": [10**12]},
            },
        },
        "huge-shape-product": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {"__ndarray__": [], "dtype": "float64", "shape": [10**6, 10**6, 10**6]},
            },
        },
        "negative-shape": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {"__ndarray__": [1.0], "dtype": "float64", "shape": [-1]},
            },
        },
        "shape-not-list": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {"__ndarray__": [1.0], "dtype": "float64", "shape": "os.system"},
            },
        },
        "shape-mismatch": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {"__ndarray__": [1.0, 2.0], "dtype": "float64", "shape": [3]},
            },
        },
        "dtype-object": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {
                    "__ndarray__": coef["__ndarray__"],
                    "dtype": "object",
                    "shape": coef["shape"],
                },
            },
        },
        "dtype-O": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {"__ndarray__": coef["__ndarray__"], "dtype": "O", "shape": coef["shape"]},
            },
        },
        "dtype-string": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {"__ndarray__": ["a"], "dtype": "<U8", "shape": [1]},
            },
        },
        "dtype-void": {
            **quad,
            "state": {**quad["state"], "coef_": {"__ndarray__": [1], "dtype": "V8", "shape": [1]}},
        },
        "dtype-not-string": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {"__ndarray__": [1.0], "dtype": ["float64"], "shape": [1]},
            },
        },
        "array-of-strings": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {"__ndarray__": ["os.system"], "dtype": "float64", "shape": [1]},
            },
        },
        "array-of-tables": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {
                    "__ndarray__": [{"__surrogate__": system}],
                    "dtype": "float64",
                    "shape": [1],
                },
            },
        },
        "ragged-array": {
            **quad,
            "state": {
                **quad["state"],
                "coef_": {"__ndarray__": [[1.0], [1.0, 2.0]], "dtype": "float64", "shape": [2, 2]},
            },
        },
        "array-extra-key": {
            **quad,
            "state": {**quad["state"], "coef_": {**coef, "class": "os:system"}},
        },
        "deep-params": {**quad, "params": {"degree": 2, "x": _deep(MAX_DEPTH + 5)}},
        "deep-json-text": "[" * 200_000 + "]" * 200_000,
        "top-level-list": [system],
        "top-level-string": '"os:system"',
        "top-level-null": "null",
        "not-json": "{'class': 'os:system'}",
        "not-utf8": b'\xff\xfe{"class": "os:system"}',
        "region-models-not-a-list": {**_fitted("two-region-quadratic"), "state": {"models_": 1}},
    }
    return files


def _deep(n: int) -> object:
    value: object = 1
    for _ in range(n):
        value = {"a": value}
    return value


class _Recorder:
    def __init__(self) -> None:
        self.calls: list[str] = []

    def __call__(self, name: str):
        def record(*args, **kwargs):
            self.calls.append(name)
            raise AssertionError(f"{name} called")

        return record


@pytest.fixture
def trap(tmp_path, monkeypatch):
    """An importable evilmod in the cwd, and recorders on everything that runs commands."""
    (tmp_path / "evilmod.py").write_text(EVILMOD)
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.invalidate_caches()
    rec = _Recorder()
    for mod, name in [
        (os, "system"),
        (os, "popen"),
        (os, "execv"),
        (subprocess, "run"),
        (subprocess, "Popen"),
        (subprocess, "call"),
        (subprocess, "check_output"),
        (importlib, "import_module"),
    ]:
        monkeypatch.setattr(mod, name, rec(f"{mod.__name__}.{name}"))
    real_import = builtins.__import__

    def watched_import(name, *args, **kwargs):
        if name.split(".")[0] not in sys.modules:
            rec.calls.append(f"import {name}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", watched_import)
    yield rec
    sys.modules.pop("evilmod", None)


CORPUS = _corpus()


def test_the_corpus_is_large():
    assert len(CORPUS) >= 50


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_a_crafted_file_is_refused_without_imports_or_calls(name, trap, tmp_path):
    content = CORPUS[name]
    path = tmp_path / f"{name}.json"
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif isinstance(content, str):
        path.write_text(content)
    else:
        path.write_text(json.dumps(content))
    before = set(sys.modules)
    with pytest.raises(UQInputError) as err:
        Surrogate.load(path)
    assert "\n" not in str(err.value)
    assert set(sys.modules) - before == set()
    assert trap.calls == []
    assert "evilmod" not in sys.modules
    assert not any((tmp_path / f).exists() for f in ("PWNED", "EVIL_IMPORTED", "EVIL_CALLED"))


def test_a_crafted_results_entry_is_refused_the_same_way(trap):
    fitted = {"y": {"class": "subprocess:Popen", "params": {"args": ["id"]}, "state": {}}}
    with pytest.raises(UQInputError, match="not a registered surrogate"):
        Surrogate.from_dict(fitted["y"])
    assert trap.calls == []


@pytest.mark.parametrize(
    "name, params",
    [
        ("quadratic", {}),
        ("two-region-quadratic", {}),
        ("change-surface", {}),
        ("gp", {"n_restarts_optimizer": 0}),
        ("pce", {"degree": 2}),
    ],
)
def test_real_files_load_by_name_with_identical_predictions(name, params, tmp_path):
    rng = np.random.default_rng(1)
    X = rng.uniform(1.0, 3.0, size=(40, 2))
    y = X[:, 0] ** 2 + np.where(X[:, 0] * X[:, 1] > 4.0, 3.0 + X[:, 1], 0.0)
    sur = uqcore.load_surrogate(name, **params).fit(X, y)
    sur.save(tmp_path / "s.json")
    data = json.loads((tmp_path / "s.json").read_text())
    assert data["surrogate"] == name and "class" not in data
    loaded = Surrogate.load(tmp_path / "s.json")
    np.testing.assert_array_equal(loaded.predict(X), sur.predict(X))


def test_an_old_file_naming_a_builtin_class_still_loads(trap, tmp_path):
    data = _fitted("two-region-quadratic")
    old = copy.deepcopy(data)
    del old["surrogate"], old["format"]
    old["class"] = "uq_surrogates.two_region:TwoRegionQuadratic"
    for entry in old["state"]["models_"]:
        inner = entry["__surrogate__"]
        del inner["surrogate"], inner["format"]
        inner["class"] = "uq_surrogates.quadratic:QuadraticResponseSurface"
    loaded = Surrogate.from_dict(old)
    assert type(loaded).__name__ == "TwoRegionQuadratic"
    assert trap.calls == []
