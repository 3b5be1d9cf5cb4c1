"""Driver URLs (docs/cli.md): ``sim:WORLD``, ``naoqi://HOST:PORT``, ``arcos://HOST:PORT`` and
``arcos:///dev/ttyUSB0``; a Pioneer's cameras are OpenCV capture sources."""

from __future__ import annotations

from collections.abc import Sequence

from vtm_bt.drivers.base import Driver
from vtm_bt.errors import InputError
from vtm_bt.robots import RobotSpec


def open_driver(url: str, robot: RobotSpec, cameras: Sequence[str] = (),
                timeout: float = 2.0) -> Driver:
    """Connect to the robot at ``url``.

    Raises:
        InputError: for a URL of no known scheme.
        DriverError: when the robot cannot be reached.
    """
    if url.startswith("naoqi://"):
        from vtm_bt.drivers.naoqi import NaoqiDriver

        return NaoqiDriver(url, robot=robot, timeout=timeout)
    if url.startswith("arcos://"):
        from vtm_bt.drivers.arcos import ArcosDriver

        return ArcosDriver(url, cameras=list(cameras), robot=robot, timeout=timeout)
    raise InputError("--driver", None, f"naoqi://HOST:PORT, arcos://HOST:PORT, "
                                       f"arcos:///dev/ttyUSB0 or sim:WORLD, got {url!r}")
