"""The rerun SDK, imported only when a recording is asked for, and a private stream onto a file.

Analytics: the SDK writing a file sends nothing; the viewer and the ``rerun`` command line
follow the machine's analytics setting (``rerun analytics disable``, stored in
``$XDG_CONFIG_HOME/rerun/analytics.json``). ``viewer_environment`` gives an environment in
which they run with analytics off without touching that setting.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from types import ModuleType
from typing import Any

from vtm_bt.errors import InputError

MIN_VERSION = (0, 23)
"""The oldest rerun-sdk whose API the recordings use (``set_time`` with ``duration=``,
``rr.Scalars``); pyproject.toml's ``viz`` extra says the same."""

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


def viewer_environment(folder: str | Path) -> dict[str, str]:
    """``os.environ`` with rerun's analytics off for a viewer or ``rerun rrd`` started in it:
    a configuration saying so, written under ``folder`` and named by ``XDG_CONFIG_HOME``
    (pending events go to ``XDG_DATA_HOME``, below ``folder`` too)."""
    config = Path(folder) / "config" / "rerun"
    config.mkdir(parents=True, exist_ok=True)
    (config / "analytics.json").write_text(json.dumps({"analytics_enabled": False}))
    return {**os.environ, "XDG_CONFIG_HOME": str(config.parent),
            "XDG_DATA_HOME": str(Path(folder) / "data")}
