"""Errors that reach the user as one line (the CLI turns them into exit code 2).

The lowest module of vtm-bt: it imports nothing from the package, so every module can use it.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from pathlib import Path


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """A hint for a misspelt name: `` (did you mean 'X'?)`` for the closest candidate, or ``""``.

    Args:
        word: what was given.
        candidates: the names that would have been accepted.

    Returns:
        The hint, with a leading space, ready to append to a message; empty when no candidate
        is close enough (difflib's default cut-off, 0.6).
    """
    close = difflib.get_close_matches(str(word), [str(c) for c in candidates], n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


class VtmError(Exception):
    """Base class of every error vtm-bt reports to the user without a traceback."""


class InputError(VtmError):
    """A bad input file or argument: names the file, the place in it and what was expected.

    Args:
        source: the file (or argument name) the problem is in.
        where: a line number (1-based), a key path such as ``landmarks[2].segment``, or both
            as ``"line 12 (landmarks[2].segment)"``; None when the whole file is at fault.
        expected: what was expected, in words ("a list of two [x, y] points").
    """

    def __init__(self, source: str | Path, where: str | int | None, expected: str) -> None:
        self.source = str(source)
        self.where = where
        self.expected = expected
        place = f"{self.source}:{where}" if where not in (None, "") else self.source
        super().__init__(f"{place}: {expected}")


class DriverError(VtmError):
    """A robot driver failed: unreachable, timed out, or returned nothing usable."""
