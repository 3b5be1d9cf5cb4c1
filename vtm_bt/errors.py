"""Errors that reach the user as one line (the CLI turns them into exit code 2)."""

from __future__ import annotations

from pathlib import Path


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
