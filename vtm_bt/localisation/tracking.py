"""Where the robot is between location estimates: the estimates carried along by odometry.

A nearest-neighbour estimate (eq. 4.7) knows nothing of the last one. A robot with two narrow
forward cameras that walks on at the heading taught at one location goes on seeing that
location best for a metre or more (what it sees changes less with distance than with heading),
and its route, steered from there, keeps it walking that way: the estimate locks behind it. And
facing a corridor wall it sees the next doorway's name plates as well as this one's, so an
estimate may jump metres ahead. Odometry knows better over such distances: it is locally
accurate, only its drift grows.

``OdometryTrack`` is a small Kalman filter over the robot's position in the map frame (metres,
one variance for both axes) and the heading offset between the map and odometry frames
(radians). Between estimates the position moves with the odometry displacement, rotated into
the map frame by the offset, and its variance grows with the distance moved (``odometry_sd``
per metre); each estimate - the stored location's position, ``measurement_sd`` metres off -
pulls it back by the Kalman gain, and the robot's heading measured from the shared objects'
bearings (eq. 4.9 against the location's view heading) corrects the offset. The *gate* is the
disc of ``gate_sds`` standard deviations (prediction and measurement together) around the
predicted position, and the headings within ``heading_tolerance`` of the predicted heading:
the candidates of the next estimate are the locations inside the disc taught facing within
the tolerance (narrow cameras see other things from a location taught facing another way). A
locked estimate falls out of the gate as the prediction walks on; a jump ahead is never a
candidate. An estimate whose measured heading disagrees with the predicted one by more than
the tolerance is not folded in (a location taught facing the other way that happened to share
some objects would turn the frames' offset round).

Pure numpy: positions as (x, y) arrays, odometry as ``geometry.Pose``; no I/O.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vtm_bt.geometry import Pose, wrap_angle


@dataclass(frozen=True)
class Gate:
    """Where the next estimate may lie: a disc in the map frame.

    Attributes:
        centre: (x, y) metres, the predicted position.
        radius: metres.
        heading: the predicted heading, radians in the map frame.
        tolerance: radians either side of ``heading``.
    """

    centre: tuple[float, float]
    radius: float
    heading: float
    tolerance: float

    def holds(self, x: float, y: float, heading: float | None = None) -> bool:
        """Whether a location at (x, y) metres lies inside the disc and, unless ``heading``
        is None, was taught facing (``heading``, radians) within the tolerance of the
        predicted heading."""
        return (math.hypot(x - self.centre[0], y - self.centre[1]) <= self.radius + 1e-9
                and (heading is None
                     or abs(wrap_angle(heading - self.heading)) <= self.tolerance + 1e-9))


class OdometryTrack:
    """The robot's position between estimates (see the module docstring).

    Args:
        measurement_sd: standard error of a location estimate, metres.
        odometry_sd: standard error of the odometry per metre moved (metres per metre).
        gate_sds: radius of the gate in standard deviations of (prediction + estimate).
        heading_gain: weight of each heading measurement in the map-odometry offset, 0-1.
        heading_tolerance: radians; the gate's headings either side of the predicted one, and
            the largest disagreement of a measured heading that is folded in.

    Raises:
        ValueError: a non-positive standard error, gate or tolerance, or a gain outside
            (0, 1].
    """

    def __init__(self, measurement_sd: float = 0.3, odometry_sd: float = 0.25,
                 gate_sds: float = 2.0, heading_gain: float = 0.3,
                 heading_tolerance: float = math.radians(60.0)) -> None:
        if measurement_sd <= 0.0 or odometry_sd < 0.0 or gate_sds <= 0.0:
            raise ValueError("measurement_sd and gate_sds must be > 0, odometry_sd >= 0")
        if not 0.0 < heading_gain <= 1.0:
            raise ValueError("heading_gain must lie in (0, 1]")
        if heading_tolerance <= 0.0:
            raise ValueError("heading_tolerance must be > 0 radians")
        self.heading_tolerance = heading_tolerance
        self.measurement_var = measurement_sd ** 2
        self.odometry_sd = odometry_sd
        self.gate_sds = gate_sds
        self.heading_gain = heading_gain
        self.reset()

    def reset(self) -> None:
        """Forget the track: the next estimate starts it afresh."""
        self._xy: np.ndarray | None = None
        self._var = 0.0
        self._offset = 0.0  # map heading - odometry heading, radians
        self._odometry: Pose | None = None
        self.updates = 0

    @property
    def active(self) -> bool:
        """Whether an estimate started the track."""
        return self._xy is not None

    def predict(self, odometry: Pose) -> tuple[np.ndarray, float] | None:
        """The position (x, y) metres and its variance (m^2) at the ``odometry`` pose; None
        before the first estimate."""
        if self._xy is None or self._odometry is None:
            return None
        dx, dy = odometry.x - self._odometry.x, odometry.y - self._odometry.y
        c, s = math.cos(self._offset), math.sin(self._offset)
        moved = math.hypot(dx, dy)
        return (self._xy + np.array([c * dx - s * dy, s * dx + c * dy]),
                self._var + (self.odometry_sd * moved) ** 2)

    def gate(self, odometry: Pose) -> Gate | None:
        """The disc the next estimate must lie in; None before the first estimate."""
        predicted = self.predict(odometry)
        if predicted is None:
            return None
        xy, var = predicted
        return Gate((float(xy[0]), float(xy[1])),
                    self.gate_sds * math.sqrt(var + self.measurement_var),
                    self.heading(odometry), self.heading_tolerance)

    def heading(self, odometry: Pose) -> float:
        """The robot's heading in the map frame at the ``odometry`` pose, radians."""
        return wrap_angle(self._offset + odometry.theta)

    def update(self, xy: tuple[float, float], heading: float, odometry: Pose) -> bool:
        """Fold in an estimate: the location's position (metres) and the robot's heading
        there (radians, map frame), made at the ``odometry`` pose. Returns False, changing
        nothing, when the heading disagrees with the predicted one beyond the tolerance."""
        measured = np.asarray(xy, float)
        offset = wrap_angle(heading - odometry.theta)
        predicted = self.predict(odometry)
        if predicted is None:
            self._xy, self._var, self._offset = measured, self.measurement_var, offset
        elif abs(wrap_angle(offset - self._offset)) > self.heading_tolerance:
            return False
        else:
            prior, var = predicted
            gain = var / (var + self.measurement_var)
            self._xy = prior + gain * (measured - prior)
            self._var = (1.0 - gain) * var
            self._offset = wrap_angle(self._offset + self.heading_gain
                                      * wrap_angle(offset - self._offset))
        self._odometry = odometry
        self.updates += 1
        return True
