"""The Pioneer models an ARCOS robot may be: unit conversion factors and sonar rings.

An ARCOS robot names its model in the SYNC2 echo (``subclass``, e.g. ``p3dx-sh``), and every
client reads the SIP through that model's parameters, as ARIA does with its parameter files
(one ``params/<subclass>.p`` per model). The numbers below are those files' values:

- ``dist_conv``: millimetres per SIP position unit (DistConvFactor). Robots with the older
  firmware count in their own encoder-based units (p3dx 0.485, p3at 0.465, powerbot 0.5813); the
  ``-sh`` models (AmigoSH / ARCOS firmware) count in millimetres (1.0). Commands (MOVE, VEL,
  SETV) are millimetres and mm/s on every model: ARIA sends them unconverted.
- ``angle_conv``: radians per SIP angle unit (AngleConvFactor, 0.00153 on every model, the
  parameter files' rounding of 2 pi / 4096). HEAD and DHEAD take degrees.
- ``vel_conv``: mm/s per SIP wheel-velocity unit (VelConvFactor); ``range_conv``: millimetres
  per sonar-range unit (RangeConvFactor); both 1.0 on these models.
- ``diff_conv``: DiffConvFactor, radians per second of turning per mm/s of difference between
  the two wheels' velocities, halved: the robot turns at (right - left) / 2 * diff_conv, so
  1 / diff_conv is half its track in mm.
- ``max_vel`` (mm/s) and ``max_rvel`` (deg/s): MaxVelocity and MaxRVelocity, the models' top
  speeds.
- ``sonars``: SonarUnit lines, one (x mm, y mm, heading deg) per sonar number in the robot frame
  (x forward, y left, heading counter-clockwise from ahead), or None for a number the model
  leaves empty (the powerbot's files put an unused number at the end of every 7-sonar bank, as
  ``0 0 -180``, and list no sonar 31).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vtm_bt.errors import DriverError

SonarUnit = tuple[int, int, int]  # x mm, y mm, heading degrees (robot frame)

#: A sonar's beam, full width, radians: about 30 degrees for the Pioneers' Polaroid-type
#: transducers (the parameter files give no width; this is an assumption of vtm-bt's).
SONAR_CONE = math.radians(30.0)


@dataclass(frozen=True)
class PioneerModel:
    """One Pioneer model's ARCOS parameters (see the module docstring for the units)."""

    name: str
    dist_conv: float
    angle_conv: float
    vel_conv: float
    range_conv: float
    diff_conv: float
    max_vel: int
    max_rvel: int
    sonars: tuple[SonarUnit | None, ...]


# The P3-DX ring: 8 front sonars (0 at +90 deg, the left side, to 7 at -90) and 8 rear ones
# (8 at -90, then round the back to 15), as in p3dx.p and p3dx-sh.p.
_P3DX_RING: tuple[SonarUnit, ...] = (
    (69, 136, 90), (114, 119, 50), (148, 78, 30), (166, 27, 10),
    (166, -27, -10), (148, -78, -30), (114, -119, -50), (69, -136, -90),
    (-157, -136, -90), (-203, -119, -130), (-237, -78, -150), (-255, -27, -170),
    (-255, 27, 170), (-237, 78, 150), (-203, 119, 130), (-157, 136, 90),
)
_P3AT_RING: tuple[SonarUnit, ...] = (
    (147, 136, 90), (193, 119, 50), (227, 79, 30), (245, 27, 10),
    (245, -27, -10), (227, -79, -30), (193, -119, -50), (147, -136, -90),
    (-144, -136, -90), (-189, -119, -130), (-223, -79, -150), (-241, -27, -170),
    (-241, 27, 170), (-223, 79, 150), (-189, 119, 130), (-144, 136, 90),
)
# The PeopleBot's second (upper) ring, sonars 16-31 of peoplebot-sh.p.
_PEOPLEBOT_UPPER: tuple[SonarUnit, ...] = (
    (-20, 136, 90), (24, 119, 50), (58, 78, 30), (77, 27, 10),
    (77, -27, -10), (58, -78, -30), (24, -119, -50), (-20, -136, -90),
    (-191, -136, -90), (-237, -119, -130), (-271, -78, -150), (-290, -27, -170),
    (-290, 27, 170), (-271, 78, 150), (-237, 119, 130), (-191, 136, 90),
)
_POWERBOT_RING: tuple[SonarUnit | None, ...] = (
    (152, 278, 90), (200, 267, 65), (241, 238, 45), (274, 200, 35),
    (300, 153, 25), (320, 96, 15), (332, 33, 5), None,
    (332, -33, -5), (320, -96, -15), (300, -153, -25), (274, -200, -35),
    (241, -238, -45), (200, -267, -65), (152, -278, -90), None,
    (-298, -278, -90), (-347, -267, -115), (-388, -238, -135), (-420, -200, -145),
    (-447, -153, -155), (-467, -96, -165), (-478, -33, -175), None,
    (-478, 33, 175), (-467, 96, 165), (-447, 153, 155), (-420, 200, 145),
    (-388, 238, 135), (-347, 267, 115), (-298, 278, 90), None,
)

_ANGLE = 0.00153

MODELS: dict[str, PioneerModel] = {m.name: m for m in (
    PioneerModel("p3dx", 0.485, _ANGLE, 1.0, 1.0, 0.0056, 2200, 500, _P3DX_RING),
    PioneerModel("p3dx-sh", 1.0, _ANGLE, 1.0, 1.0, 0.0056, 2200, 500, _P3DX_RING),
    PioneerModel("p3at", 0.465, _ANGLE, 1.0, 1.0, 0.0034, 1200, 300, _P3AT_RING),
    PioneerModel("p3at-sh", 1.0, _ANGLE, 1.0, 1.0, 0.0034, 1200, 300, _P3AT_RING),
    PioneerModel("peoplebot-sh", 1.0, _ANGLE, 1.0, 1.0, 0.006, 2200, 500,
                 _P3DX_RING + _PEOPLEBOT_UPPER),
    PioneerModel("powerbot", 0.5813, _ANGLE, 1.0, 1.0, 0.00373, 2000, 360, _POWERBOT_RING),
)}

#: The model ``vtm-bt serve pioneer`` announces unless told otherwise.
DEFAULT_MODEL = "p3dx-sh"


def model_named(name: str, where: str = "arcos") -> PioneerModel:
    """The model called ``name`` (case-insensitive, as the SYNC2 echo or ``?model=`` names it).

    Raises:
        DriverError: for a model not in the table, listing the known ones.
    """
    model = MODELS.get(name.strip().lower())
    if model is None:
        raise DriverError(f"{where}: unknown Pioneer model {name!r}; known: "
                          f"{', '.join(MODELS)} (choose one with ?model=NAME)")
    return model
