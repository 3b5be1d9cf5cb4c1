"""Output files: checked before the work that fills them, so that a bad path costs nothing.

``check_output`` runs when a command starts (before teaching or running): it refuses a path
whose folder is missing or is a file, a path that is a folder, and places the user may not
write. What it cannot foresee (a disk that fills up, /dev/full) fails when the file is
written; then ``OutputError`` carries the work's result, so that the caller still reports it.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vtm_bt.errors import InputError


class OutputError(InputError):
    """Writing an output failed after the work was done.

    Attributes:
        result: what the work produced (a run's report, a taught map), for the caller to keep.
    """

    def __init__(self, path: str | Path, reason: str, result: Any = None) -> None:
        super().__init__(path, None, f"a writable file ({reason})")
        self.result = result


def check_output(path: str | Path, option: str, make_folder: bool = False) -> Path:
    """The path, if a file can be created or replaced there.

    Args:
        path: the output file.
        option: the command-line option that named it, for the message.
        make_folder: create a missing folder (and its parents) instead of refusing.

    Raises:
        InputError: naming the path and the option: its folder is missing or not a folder, it
            is a folder, or it (or its folder) is not writable.
    """
    out = Path(path)
    folder = out.parent
    if out.is_dir():
        raise InputError(out, None, f"a file name for {option}, not a folder")
    if make_folder and not folder.exists():
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise InputError(out, None, f"a file in a folder that can be made for {option} "
                                        f"({error.strerror})") from None
    if not folder.exists():
        raise InputError(out, None, f"a file in an existing folder for {option} "
                                    f"({folder} does not exist)")
    if not folder.is_dir():
        raise InputError(out, None, f"a file in a folder for {option} ({folder} is a file)")
    if out.exists() and not os.access(out, os.W_OK):
        raise InputError(out, None, f"a writable file for {option} (it is read-only)")
    if not out.exists() and not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(out, None, f"a file in a writable folder for {option} "
                                    f"({folder} is not writable)")
    return out


def write_or_keep(path: str | Path, write: Callable[[Path], None], result: Any = None) -> None:
    """``write(path)``; when that fails (a full disk), ``write`` into the temporary folder.

    Raises:
        OutputError: naming ``path``, why it failed and where the output was kept instead.
    """
    try:
        write(Path(path))
        return
    except OSError as error:
        reason = error.strerror or str(error)
    kept = Path(tempfile.gettempdir()) / f"{Path(path).stem}-{os.getpid()}{Path(path).suffix}"
    try:
        write(kept)
        reason += f"; it was written to {kept} instead"
    except OSError as error:
        reason += f"; it could not be written elsewhere either ({error.strerror})"
    raise OutputError(path, reason, result)


def write_text_or_keep(path: str | Path, text: str, result: Any = None) -> None:
    """``write_or_keep`` for a text file."""
    write_or_keep(path, lambda target: target.write_text(text), result)
