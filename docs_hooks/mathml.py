"""MkDocs hook: the site's formulas rendered to MathML when the site is built.

``pymdownx.arithmatex`` (generic mode) leaves each formula as TeX in
``<span class="arithmatex">\\(...\\)</span>`` or ``<div class="arithmatex">\\[...\\]</div>``;
this hook converts it with ``latex2mathml`` (pure Python, in the ``docs`` extra) into
MathML, which browsers draw natively. The site therefore needs no script and no CDN and
shows the same formulas offline. A formula that cannot be converted is a build error.
"""

from __future__ import annotations

import html
import re

from latex2mathml.converter import convert

_MATH = re.compile(
    r'<(?P<tag>span|div) class="arithmatex">\s*(?:\\\((?P<inline>.*?)\\\)|\\\[(?P<block>.*?)\\\])\s*</(?P=tag)>',
    re.S,
)


def to_mathml(tex: str, display: bool) -> str:
    """One TeX formula (HTML-escaped as arithmatex writes it) as a MathML element."""
    mathml = convert(html.unescape(tex).strip(), display="block" if display else "inline")
    return mathml.replace("\\_", "_")  # an escaped underscore inside \text{...}


def on_page_content(content: str, page, **kwargs) -> str:  # noqa: ANN001 - mkdocs hook
    def replace(match: re.Match[str]) -> str:
        display = match["block"] is not None
        tex = match["block"] if display else match["inline"]
        try:
            mathml = to_mathml(tex, display)
        except Exception as exc:  # noqa: BLE001 - name the formula and the page
            raise ValueError(f"{page.file.src_path}: cannot render {tex[:80]!r}: {exc}") from exc
        return f'<{match["tag"]} class="arithmatex">{mathml}</{match["tag"]}>'

    return _MATH.sub(replace, content)
