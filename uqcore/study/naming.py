"""Names that become parts of file paths: case labels and checked path components.

Everything the program writes is built from components that pass :func:`check_component`
and joined by :func:`path_under`, which refuses a path that leaves its root. Labels of
surrogates, study names and output names are checked when a study is read, before any
computing, so a crafted name fails in one line instead of writing outside ``--out``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

from uqcore.errors import UQInputError

#: A file-name component: letters, digits and ``. _ = + -``, not starting with a dot or a
#: dash, at most 100 characters. No separators, no ``..``, nothing a shell or a file system
#: reads specially.
COMPONENT = re.compile(r"[A-Za-z0-9_][A-Za-z0-9._=+-]{0,99}")


def is_component(text: str) -> bool:
    """Whether ``text`` may be used as one component of a file name."""
    return isinstance(text, str) and COMPONENT.fullmatch(text) is not None and ".." not in text


def check_component(text: object, field: str) -> str:
    """Return ``text`` if it is a safe file-name component; else a one-line input error."""
    if not isinstance(text, str) or not is_component(text):
        raise UQInputError(
            field,
            f"{text!r} cannot be part of a file name",
            "use letters, digits and . _ = + - only (no '/', no '..', at most 100 characters, "
            "not starting with '.' or '-')",
        )
    return text


def _number(value: float) -> str:
    return format(float(value), "g")


def case_label(swept: Mapping[str, float]) -> str:
    """The label of a case from its swept values, e.g. ``velocity=23`` or
    ``velocity=23_alpha=1.5``; ``""`` when nothing is swept (the study has one case)."""
    return "_".join(f"{name}={_number(value)}" for name, value in swept.items())


def file_stem(*parts: str) -> str:
    """Join the non-empty parts with ``_``: ``file_stem("pdf", "rms_tip", "")`` is
    ``pdf_rms_tip``. Each part must be a safe component."""
    stem = "_".join(p for p in parts if p)
    return check_component(stem, "file name")


def path_under(root: str | Path, name: str) -> Path:
    """``root / name`` for a checked file name, guaranteed to stay inside ``root``."""
    check_component(name, "file name")
    root = Path(root)
    path = root / name
    if path.resolve().parent != root.resolve():
        raise UQInputError("file name", f"{name!r} leaves {root}", "use a plain file name")
    return path
