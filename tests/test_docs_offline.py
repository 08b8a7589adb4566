"""The documentation site works offline: formulas rendered at build time, no CDN."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_mkdocs_config_loads_nothing_from_other_sites():
    config = (ROOT / "mkdocs.yml").read_text()
    assert "extra_javascript" not in config and "cdn" not in config.lower()
    assert re.search(r"^  font: false", config, re.M)  # no font CDN
    assert "docs_hooks/mathml.py" in config


def _hook():
    pytest.importorskip("latex2mathml", reason="the docs extra: pip install -e '.[docs]'")
    spec = importlib.util.spec_from_file_location("mathml_hook", ROOT / "docs_hooks" / "mathml.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_formulas_become_mathml():
    hook = _hook()
    page = SimpleNamespace(file=SimpleNamespace(src_path="x.md"))
    html = (
        '<p>with <span class="arithmatex">\\(a &lt; b_1\\)</span> and</p>\n'
        '<div class="arithmatex">\\[\\frac{E h^3}{12} \\texttt{clamp\\_start}\\]</div>'
    )
    out = hook.on_page_content(html, page)
    assert out.count("<math") == 2 and "\\(" not in out and "\\[" not in out
    assert 'display="inline"' in out and 'display="block"' in out
    assert "<mfrac>" in out and "<msub>" in out and "clamp_start" in out
    assert hook.on_page_content("<p>no maths</p>", page) == "<p>no maths</p>"
