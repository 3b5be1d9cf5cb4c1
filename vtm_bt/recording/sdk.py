"""The rerun SDK, imported only when a recording is asked for, and a private stream onto a file.

Analytics: the SDK writing a file (no viewer spawned, no network sink) sends and queues
nothing; the viewer and the ``rerun`` command line follow the machine's setting (``rerun
analytics disable``, kept in ``$XDG_CONFIG_HOME/rerun/analytics.json``; docs/recordings.md).
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType
from typing import Any

from vtm_bt.errors import InputError

MIN_VERSION = (0, 46)
"""The oldest rerun-sdk the recordings are tested with (they use ``set_time`` with
``duration=``, ``rr.Scalars`` and ``send_columns``); pyproject.toml's ``viz`` extra says the
same."""

APPLICATION = "vtm-bt"


def rerun(option: str = "--record") -> ModuleType:
    """The ``rerun`` module.

    Raises:
        InputError: naming ``option``: rerun-sdk is missing (or too old); the message says
            ``pip install 'vtm-bt[viz]'``.
    """
    try:
        import rerun as rr
    except ImportError:
        rr = None
    version = tuple(int(p) for p in getattr(rr, "__version__", "0.0").split(".")[:2]
                    if p.isdigit())
    if rr is None or version < MIN_VERSION:
        wanted = ".".join(map(str, MIN_VERSION))
        raise InputError(option, None, f"rerun-sdk >= {wanted} for recordings "
                         "(pip install 'vtm-bt[viz]')")
    return rr


def open_stream(path: str | Path, recording_id: str | None = None) -> Any:
    """A private ``rr.RecordingStream`` (never the global one) saving to ``path``."""
    rr = rerun()
    stream = rr.RecordingStream(APPLICATION, recording_id=recording_id)
    stream.save(str(path))
    return stream


def close_stream(stream: Any) -> None:
    """Flush everything logged to the file and close it."""
    stream.flush()
    stream.disconnect()

