"""Heading correction against the estimated location (thesis eq. 4.9, section 4.3.6).

Sign: ``body_x`` is counter-clockwise positive (an object to the left is positive). With world
bearing b of a landmark and robot heading h, ``body_x = b - h``; so ``body_x now - body_x stored``
equals ``h_stored - h_now``: the counter-clockwise turn that restores the taught heading.
A landmark further left than when taught means the robot is turned right: turn left (positive).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from vtm_bt.geometry import wrap_angle
from vtm_bt.mapping.model import Location
from vtm_bt.vision.detection import Detection


def taught_heading_turn(detections: Sequence[Detection], location: Location) -> float | None:
    """Eq. 4.9 as a circular mean: the counter-clockwise turn (radians, [-pi, pi)) that faces
    the robot as it was taught at ``location``, i.e. its view heading minus the robot's
    heading now; None when no object is shared."""
    diffs = [d.body_x - location.detections[d.model].body_x
             for d in detections if d.model in location.detections]
    if not diffs:
        return None
    angles = np.asarray(diffs, dtype=float)
    return math.atan2(float(np.sin(angles).mean()), float(np.cos(angles).mean()))


def heading_correction(detections: Sequence[Detection], location: Location,
                       steer: float | None = None) -> float | None:
    """Eq. 4.9 as a circular mean, plus the steering offset: the turn that faces the robot as
    it was taught there (the mean), then along the steering heading.

    Args:
        detections: current detections (``body_x`` in radians, CCW positive).
        location: the estimated stored location.
        steer: the heading to steer along from there, radians in the map frame (a route's,
            ``route_plan``); None: the location's own (``pose.theta``, its path's).

    Returns:
        The counter-clockwise turn in radians, in [-pi, pi); None when no object is shared.
    """
    mean = taught_heading_turn(detections, location)
    return None if mean is None else wrap_angle(mean + steer_offset(location, steer))


def steer_offset(location: Location, steer: float | None = None) -> float:
    """What a correction adds to face the steering heading instead of the taught view heading:
    ``steer`` (radians, map frame; a route's) minus the location's view heading, or the
    location's own steering offset when ``steer`` is None."""
    return location.steer_offset if steer is None else wrap_angle(steer - location.view_heading)


def fixed_step_turn(correction: float, step: float, dead_band: float) -> float:
    """The Pioneer's turn: a fixed step toward the correction, nothing inside the dead band.

    Args:
        correction: wanted counter-clockwise turn, radians.
        step: the fixed turn, radians (> 0); the thesis used 5 degrees.
        dead_band: no turn while ``|correction| <= dead_band``, radians (>= 0).

    Returns:
        ``+step``, ``-step`` or 0.0, radians counter-clockwise.

    Raises:
        ValueError: step not positive or dead band negative.
    """
    if step <= 0.0 or dead_band < 0.0:
        raise ValueError("step must be > 0 and dead_band >= 0 (radians)")
    wanted = wrap_angle(correction)
    if abs(wanted) <= dead_band:
        return 0.0
    return math.copysign(step, wanted)


def turn_for(correction: float, step: float = 0.0, dead_band: float = 0.0,
             max_turn: float = math.pi / 2, sharp: float = 0.0) -> float:
    """The turn an embodiment makes for a correction, radians counter-clockwise.

    ``step`` = 0 turns the full correction clipped to +-``max_turn`` (the Nao); ``step`` > 0
    is ``fixed_step_turn`` (the Pioneer), except that a correction beyond ``sharp`` (> 0) is
    turned in full on the spot, clipped likewise: a corner or a junction, where fixed steps
    would need metres to come round. All radians.
    """
    if step > 0.0 and not (sharp > 0.0 and abs(wrap_angle(correction)) > sharp):
        return fixed_step_turn(correction, step, dead_band)
    return max(-max_turn, min(max_turn, wrap_angle(correction)))
