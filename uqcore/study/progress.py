"""Progress bars of a study run: one bar per stage, on stderr, only on a terminal."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


class Progress:
    """Rich progress bars on stderr; silent when ``quiet`` or stderr is not a terminal."""

    def __init__(self, quiet: bool = True) -> None:
        self._bar: Any = None
        if not quiet:
            from rich.console import Console

            console = Console(stderr=True)
            if console.is_terminal:
                from rich.progress import (
                    BarColumn,
                    MofNCompleteColumn,
                    TimeElapsedColumn,
                )
                from rich.progress import Progress as RichProgress

                self._bar = RichProgress(
                    "{task.description}",
                    BarColumn(),
                    MofNCompleteColumn(),
                    TimeElapsedColumn(),
                    console=console,
                    transient=False,
                )

    def __enter__(self) -> Progress:
        if self._bar is not None:
            self._bar.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.stop()

    def task(self, description: str, total: int) -> Callable[[int], None]:
        """Start a bar; returns a function that advances it."""
        bar = self._bar
        if bar is None:
            return lambda n: None
        tid = bar.add_task(description, total=total)
        return lambda n: bar.advance(tid, n)
