"""Errors a user can fix: each carries the field at fault and the fix, on one line."""

from __future__ import annotations


def plural(n: int, word: str) -> str:
    """``1 point``, ``2 points``: a count and its noun for a message."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


class UQError(Exception):
    """Base class of every error uqcore raises on purpose."""


class UQInputError(UQError, ValueError):
    """Bad user input: names the field and says how to fix it.

    The CLI prints ``str(err)`` as a single line and exits with code 2, without a traceback.

    Parameters
    ----------
    field
        Dotted name of the offending field (``"random.thickness.std"``, ``"surrogate"``).
    problem
        What is wrong, in a few words.
    fix
        What the user should do instead.
    """

    def __init__(self, field: str, problem: str, fix: str | None = None) -> None:
        self.field = field
        self.problem = problem
        self.fix = fix
        message = f"{field}: {problem}"
        if fix:
            message += f" ({fix})"
        super().__init__(message)


class UnknownPluginError(UQInputError):
    """A plugin name that no installed package registers."""


class PluginError(UQError, TypeError):
    """A plugin registers something uqcore cannot use (a class of the wrong kind)."""
