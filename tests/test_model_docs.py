"""docs/studies.md lists the built-in models exactly as their own specs describe them."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

from uqcore.plugins import get_registry

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "docs" / "studies.md"
_spec = importlib.util.spec_from_file_location("model_docs", ROOT / "docs_hooks" / "model_docs.py")
model_docs = importlib.util.module_from_spec(_spec)
sys.modules["model_docs"] = model_docs
_spec.loader.exec_module(model_docs)
BEGIN, END = model_docs.BEGIN, model_docs.END
builtin_models, generated_part = model_docs.builtin_models, model_docs.generated_part
models_markdown, option_help = model_docs.models_markdown, model_docs.option_help
replace_section = model_docs.replace_section


def test_the_models_section_of_the_docs_matches_the_specs():
    text = STUDIES.read_text()
    assert generated_part(text) == models_markdown(), (
        "docs/studies.md is out of date with the models' specs: "
        "run `python docs_hooks/model_docs.py docs/studies.md`"
    )


def test_every_builtin_model_input_output_and_option_is_listed():
    names = [n for n, _ in builtin_models()]
    assert {"delta-wing", "hopf", "ishigami", "jump"} <= set(names)
    part = generated_part(STUDIES.read_text())
    for name, cls in builtin_models():
        model = cls()
        section = part.split(f"#### `{name}`")[1].split("#### ")[0]
        for spec in (*model.inputs, *model.outputs):
            assert f"| `{spec.name}` |" in section, (name, spec.name)
        for option in cls.option_names():
            assert f"| `{option}` |" in section, (name, option)
    assert get_registry().get("model", "delta-wing").cls in dict(builtin_models()).values()


def test_a_changed_spec_makes_the_section_differ():
    text = replace_section(f"a\n{BEGIN}\nold\n{END}\nb\n", "new\n")
    assert text == f"a\n{BEGIN}\n\nnew\n\n{END}\nb\n" and generated_part(text) == "new\n"
    assert generated_part(STUDIES.read_text().replace("| free-stream speed U |", "| x |", 1)) != (
        models_markdown()
    )


def test_option_help_reads_grouped_numpy_parameters():
    class Demo:
        """Demo.

        Parameters
        ----------
        a, b
            Two lengths (m),
            continued.
        c
            Third.

        Notes
        -----
        d
            not a parameter.
        """

    assert option_help(Demo) == {
        "a": "Two lengths (m), continued.",
        "b": "Two lengths (m), continued.",
        "c": "Third.",
    }
