"""A progress bar for long work (tqdm): drawn on a terminal, silent otherwise."""

from __future__ import annotations

import sys
from typing import TextIO

from tqdm import tqdm


class Progress:
    """``Progress(total, label)``; call ``advance()`` per item and ``close()`` at the end.

    Draws to ``stream`` (stderr) only when it is a terminal (or ``enabled`` says so), at most
    10 times a second; the bar stays on its line when closed.
    """

    def __init__(self, total: int, label: str, stream: TextIO | None = None,
                 enabled: bool | None = None) -> None:
        self.total = max(total, 1)
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = _isatty(self.stream) if enabled is None else bool(enabled)
        self.done = 0
        self._bar = tqdm(total=self.total, desc=label, file=self.stream,
                         disable=not self.enabled, mininterval=0.1, leave=True,
                         dynamic_ncols=True)

    def advance(self, n: int = 1) -> None:
        self.done += n
        self._bar.update(n)

    def close(self) -> None:
        self._bar.close()


def _isatty(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False
