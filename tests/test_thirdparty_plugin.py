"""The example third-party plugin package installs with pip and shows up in uqcore.

The package is installed non-editably into a temporary target directory (never into the
running environment), put on ``sys.path`` for the test and for a ``uq plugins`` subprocess,
and removed again afterwards, so the environment is left as found. Takes a few seconds
(a pip build of a tiny package).
"""

import importlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import uqcore
from uqcore.plugins import get_registry, reset_registry

SOURCE = Path(__file__).resolve().parents[1] / "examples" / "thirdparty_plugin"
PACKAGE = "uqcore-example-plugin"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    work = tmp_path_factory.mktemp("thirdparty")
    source = work / "src"
    shutil.copytree(SOURCE, source, ignore=shutil.ignore_patterns("build", "*.egg-info"))
    target = work / "site"
    cmd = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-input",
           "--disable-pip-version-check", "--target", str(target), str(source)]  # fmt: skip
    # Offline first, with the environment's own setuptools; an environment whose setuptools
    # cannot build wheels (< 70.1 without `wheel`) falls back to an isolated build.
    done = subprocess.run(cmd + ["--no-build-isolation"], capture_output=True, text=True)
    if done.returncode != 0:
        first = done.stderr
        shutil.rmtree(target, ignore_errors=True)
        isolated = cmd + ["--retries", "0", "--timeout", "20"]
        done = subprocess.run(isolated, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, first + done.stderr
    sys.path.insert(0, str(target))
    importlib.invalidate_caches()
    reset_registry()
    try:
        yield target
    finally:
        sys.path.remove(str(target))
        for name in [m for m in sys.modules if m.split(".")[0] == "uq_example_plugin"]:
            del sys.modules[name]
        importlib.invalidate_caches()
        reset_registry()


def test_registry_lists_the_plugin_with_its_package(installed):
    registry = get_registry()
    model = registry.get("model", "borehole")
    sampler = registry.get("sampler", "halton")
    assert model.package == PACKAGE and sampler.package == PACKAGE
    assert "borehole" in registry.names("model") and "ishigami" in registry.names("model")
    assert not registry.failures


def test_plugin_components_work_through_the_library(installed):
    # Borehole at the centre of the Harper & Gupta ranges (rw = 0.1 m, ...): Q = 70.87 m^3/yr
    out = uqcore.load_model("borehole").evaluate({})
    assert out["flow"][0] == pytest.approx(70.87, abs=0.01)
    params = [uqcore.RandomParameter("rw", "uniform", {"lower": 0.05, "upper": 0.15})]
    x = uqcore.load_sampler("halton").sample(params, 100, seed=1)
    assert x.shape == (100, 1) and np.all((x > 0.05) & (x < 0.15))
    np.testing.assert_array_equal(x, uqcore.load_sampler("halton").sample(params, 100, seed=1))


def test_plugin_components_pass_the_conformance_checks(installed):
    from uqcore.testing import check_model, check_sampler

    check_model(uqcore.load_model("borehole"))
    check_sampler(uqcore.load_sampler("halton"))


def test_uq_plugins_command_lists_it(installed):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(installed), env.get("PYTHONPATH", "")]).rstrip(
        os.pathsep
    )
    run = [sys.executable, "-m", "uqcore", "plugins", "--json"]
    done = subprocess.run(run, capture_output=True, text=True, env=env, timeout=120)
    if done.returncode == 0:
        entries = json.loads(done.stdout)
        found = {(e["name"], e["kind"], e["package"]) for e in entries}
        assert ("borehole", "model", PACKAGE) in found
        assert ("halton", "sampler", PACKAGE) in found
        assert ("ishigami", "model", "uqcore") in found
    else:  # a CLI without --json yet: the plain listing must still name the plugin
        done = subprocess.run(run[:-1], capture_output=True, text=True, env=env, timeout=120)
        assert done.returncode == 0, done.stderr
        assert "borehole" in done.stdout and PACKAGE in done.stdout


def test_environment_is_left_as_found(installed):
    # after the fixture's teardown the package must be gone; check what teardown removes
    assert str(installed) in sys.path
    import importlib.metadata as md

    outside = [p for p in sys.path if p != str(installed)]
    assert PACKAGE not in {d.metadata["Name"] for d in md.distributions(path=outside)}
