"""The plugin registry: broken third-party plugins are isolated; unknown names get help."""

import importlib
import os
import subprocess
import sys
import warnings

import pytest

import uqcore
from uqcore.errors import UnknownPluginError, UQInputError
from uqcore.plugins import get_registry, reset_registry


def _fake_distribution(root, dist, module, body):
    """A package ``dist`` on disk whose ``uqcore`` entry point is ``module`` (with ``body``)."""
    info = root / f"{dist.replace('-', '_')}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[uqcore]\n{dist} = {module}\n")
    package = root / module.split(".")[0]
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "plugin.py").write_text(body)


@pytest.fixture
def on_path(tmp_path):
    sys.path.insert(0, str(tmp_path))
    importlib.invalidate_caches()
    reset_registry()
    yield tmp_path
    sys.path.remove(str(tmp_path))
    for name in [m for m in sys.modules if m.startswith("uq_fake_")]:
        del sys.modules[name]
    importlib.invalidate_caches()
    reset_registry()


def test_broken_plugin_gives_one_warning_naming_it_and_the_rest_works(on_path):
    _fake_distribution(
        on_path, "broken-uq-plugin", "uq_fake_broken.plugin", "import no_such_module_xyz\n"
    )
    _fake_distribution(
        on_path,
        "fine-uq-plugin",
        "uq_fake_fine.plugin",
        "import uqcore\nfrom uq_samplers.montecarlo import RandomMonteCarlo\n\n"
        "@uqcore.hookimpl\ndef register_samplers(register):\n"
        "    register('fine-random', RandomMonteCarlo)\n",
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        registry = get_registry()
        get_registry()  # built once: no second warning
    plugin_warnings = [w for w in caught if "uqcore plugin" in str(w.message)]
    assert len(plugin_warnings) == 1
    text = str(plugin_warnings[0].message)
    assert "broken-uq-plugin" in text and "no_such_module_xyz" in text
    assert issubclass(plugin_warnings[0].category, RuntimeWarning)
    assert set(registry.failures) == {"broken-uq-plugin"}
    # everything else still loads: the built-ins and the healthy third-party plugin
    assert registry.get("sampler", "fine-random").package == "fine-uq-plugin"
    p = [uqcore.RandomParameter("x", "uniform", {"lower": 0.0, "upper": 1.0})]
    assert uqcore.load_sampler("lhs").sample(p, 4, seed=0).shape == (4, 1)
    assert uqcore.load_model("ishigami").evaluate({"x1": [0.0]})["y"][0] == 0.0


def test_plugin_whose_hook_registers_a_name_twice_warns(on_path):
    _fake_distribution(
        on_path,
        "shadow-uq-plugin",
        "uq_fake_shadow.plugin",
        "import uqcore\nfrom uq_samplers.montecarlo import RandomMonteCarlo\n\n"
        "class Mine(RandomMonteCarlo):\n    pass\n\n"
        "@uqcore.hookimpl\ndef register_samplers(register):\n    register('lhs', Mine)\n",
    )
    with pytest.warns(RuntimeWarning, match="sampler 'lhs' from '.*' replaces"):
        get_registry()


@pytest.mark.parametrize(
    ("kind", "name", "suggestion"),
    [("sampler", "sobl", "sobol"), ("sampler", "box-muller", "boxmuller"),
     ("model", "ishigamy", "ishigami"), ("model", "hopf-model", "hopf")],
)  # fmt: skip
def test_unknown_names_suggest_close_matches(kind, name, suggestion):
    load = {"sampler": uqcore.load_sampler, "model": uqcore.load_model}[kind]
    with pytest.raises(UnknownPluginError, match=rf"^{kind}: no {kind} named '{name}'") as err:
        load(name)
    assert f"did you mean '{suggestion}'" in str(err.value)
    assert "\n" not in str(err.value)


def test_unknown_name_without_close_match_lists_the_known_ones():
    with pytest.raises(UnknownPluginError, match=r"known samplers: .*boxmuller.*`uq plugins`"):
        uqcore.load_sampler("qqqqqqq")


def test_unknown_option_suggests_the_right_one():
    with pytest.raises(UQInputError, match=r"^sampler\.ccd\.alpah: unknown option .*'alpha'"):
        uqcore.load_sampler("ccd", alpah=1.2)
    with pytest.raises(UQInputError, match=r"^model\.hopf\.varient: unknown option .*'variant'"):
        uqcore.load_model("hopf", varient="subcritical")


# -- UQCORE_PLUGINS, hook calls and kind checks ----------------------------------------------
FINE_BODY = (
    "import uqcore\nfrom uq_samplers.montecarlo import RandomMonteCarlo\n\n"
    "@uqcore.hookimpl\ndef register_samplers(register):\n"
    "    register('fine-random', RandomMonteCarlo)\n"
)


def test_uqcore_plugins_loads_only_the_named_entry_points(on_path, monkeypatch):
    _fake_distribution(on_path, "fine-uq-plugin", "uq_fake_fine.plugin", FINE_BODY)
    # one built-in by entry-point name, the third-party one by its package name
    monkeypatch.setenv("UQCORE_PLUGINS", " testmodels , fine-uq-plugin")
    registry = get_registry()
    assert registry.names("sampler") == ["fine-random"]
    assert "ishigami" in registry.names("model") and "delta-wing" not in registry.names("model")
    assert registry.names("surrogate") == []
    assert {"samplers", "surrogates", "deltawing"} <= set(registry.skipped)
    with pytest.raises(UnknownPluginError, match=r"UQCORE_PLUGINS leaves out .*surrogates"):
        uqcore.load_surrogate("qqqqqqq")


def test_uqcore_plugins_empty_loads_none_but_code_registered_ones(on_path, monkeypatch):
    monkeypatch.setenv("UQCORE_PLUGINS", "")
    registry = get_registry()
    assert registry.all() == []
    import uq_testmodels.plugin

    registry.add_plugin(uq_testmodels.plugin, package="mine")
    assert registry.get("model", "hopf").package == "mine"


def test_uqcore_plugins_naming_nothing_installed_warns_with_the_installed_names(
    on_path, monkeypatch
):
    monkeypatch.setenv("UQCORE_PLUGINS", "samplerz,testmodels")
    with pytest.warns(RuntimeWarning, match=r"names no installed plugin 'samplerz'.*testmodels"):
        registry = get_registry()
    assert "ishigami" in registry.names("model")


def test_uqcore_plugins_keeps_unselected_plugins_unimported():
    """A study of an analytic model never imports the delta wing (numba, a second of import)."""
    code = (
        "import sys, uqcore; uqcore.load_model('ishigami'); uqcore.load_sampler('lhs');"
        "print('uq_deltawing' in sys.modules, 'numba' in sys.modules)"
    )
    env = {**os.environ, "UQCORE_PLUGINS": "testmodels,samplers"}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "False"]


def test_import_uqcore_and_help_import_neither_scipy_nor_sklearn():
    code = (
        "import sys, uqcore, uqcore.cli;"
        "print(any(m.split('.')[0] in ('scipy', 'sklearn') for m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"
    assert uqcore.Model is uqcore.model.Model  # the lazy names resolve


def test_hooks_are_called_through_pluggys_hook_caller(on_path, monkeypatch):
    monkeypatch.setenv("UQCORE_PLUGINS", "")
    registry = get_registry()
    calls = []
    registry.manager.add_hookcall_monitoring(
        lambda name, impls, kwargs: calls.append((name, [i.plugin_name for i in impls])),
        lambda outcome, name, impls, kwargs: None,
    )
    import uq_samplers.plugin

    registry.add_plugin(uq_samplers.plugin, package="mine", name="mine-samplers")
    assert ("register_samplers", ["mine-samplers"]) in calls
    assert registry.names("sampler")


WRONG_KIND_BODY = (
    "import uqcore\nfrom uq_samplers.montecarlo import RandomMonteCarlo\n\n"
    "class NotAModel:\n    pass\n\n"
    "@uqcore.hookimpl\ndef register_samplers(register):\n"
    "    register('wrong-random', RandomMonteCarlo)\n\n"
    "@uqcore.hookimpl\ndef register_models(register):\n"
    "    register('not-a-model', NotAModel)\n"
)


def test_a_class_of_the_wrong_kind_skips_the_plugin_with_one_warning_naming_it(on_path):
    _fake_distribution(on_path, "wrong-uq-plugin", "uq_fake_wrong.plugin", WRONG_KIND_BODY)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        registry = get_registry()
    text = [str(w.message) for w in caught if "wrong-uq-plugin" in str(w.message)]
    assert len(text) == 1 and "\n" not in text[0]
    assert "not-a-model" in text[0] and "NotAModel" in text[0] and "uqcore.model.Model" in text[0]
    assert set(registry.failures) == {"wrong-uq-plugin"}
    # nothing of the rejected plugin is registered, not even its valid sampler
    assert "wrong-random" not in registry.names("sampler") and "lhs" in registry.names("sampler")
    assert not any(p is sys.modules["uq_fake_wrong.plugin"] for p in registry.manager.get_plugins())


@pytest.mark.parametrize(
    ("kind", "obj", "what"),
    [("model", "uq_samplers.montecarlo:RandomMonteCarlo", "RandomMonteCarlo"),
     ("sampler", "uq_testmodels.ishigami:Ishigami", "Ishigami"),
     ("surrogate", "builtins:dict", "dict"),
     ("surrogate", None, "NoneType")],
)  # fmt: skip
def test_add_plugin_rejects_a_class_of_the_wrong_kind(kind, obj, what):
    from uqcore.errors import PluginError
    from uqcore.plugins import PluginRegistry

    if obj is not None:
        module, _, name = obj.partition(":")
        obj = getattr(importlib.import_module(module), name)

    class Plugin:
        @uqcore.hookimpl
        def register_models(self, register):
            if kind == "model":
                register("bad", obj)

        @uqcore.hookimpl
        def register_samplers(self, register):
            if kind == "sampler":
                register("bad", obj)

        @uqcore.hookimpl
        def register_surrogates(self, register):
            if kind == "surrogate":
                register("bad", obj)

    registry = PluginRegistry()
    expected = rf"^plugin 'mine' \(package 'pkg'\): registers {kind} 'bad' as {what}, which is not"
    with pytest.raises(PluginError, match=expected + r" a uqcore\.\w+\.\w+ subclass") as err:
        registry.add_plugin(Plugin(), package="pkg", name="mine")
    assert "\n" not in str(err.value)
    assert registry.all() == [] and registry.manager.get_plugins() == set()
