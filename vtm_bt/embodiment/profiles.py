"""Embodiment profiles: which class each tree leaf name binds to, with what default parameters.

A tree file names leaves (``LookAround``, ``StepForward``...); the embodiment binds them, so
``--embodiment`` runs one tree on either robot (docs/extending.md, thesis 3.3.2):

- Nao: a 10-view head scan (yaw -60..60 in 30-degree steps x pitch +-10), the full heading
  correction, 25 cm steps, front sonars (evade within 0.4 m), 45-degree exploring turns.
- Pioneer: two fixed cameras (no look-around), fixed 5-degree turns with a +-5-degree dead band
  (a correction beyond 45 degrees turned on the spot), 5 cm steps in a continuous loop, a
  range finder (evade within 0.5 m), 30-degree exploring turns.

The shipped trees set none of these, so that ``--embodiment`` changes them all; a parameter
written in a tree file wins over the embodiment's.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import partial

from behaviours import (
    AtTarget,
    CorrectOrientation,
    Detect,
    EstimateLocation,
    Explore,
    FollowRoute,
    LookAround,
    ObstacleAvoid,
    StepForward,
    Stop,
)
from behaviours.perception import scan_views
from vtm_bt.localisation.estimate import DEFAULT_PROPERTIES
from vtm_bt.robots import NAO, PIONEER, RobotSpec
from vtm_bt.trees.loader import LeafFactory, Registry


@dataclass(frozen=True)
class Embodiment:
    """A robot plus the leaf bindings and defaults that suit it.

    Attributes:
        name: "nao" or "pioneer".
        robot: the physical description (cameras, sensors, motion).
        yaws, pitches: look-around head views, degrees (teaching uses the same).
        step: walking step of StepForward, metres.
        leaves: leaf name -> factory (a class, or functools.partial with defaults).
    """

    name: str
    robot: RobotSpec
    yaws: tuple[float, ...]
    pitches: tuple[float, ...]
    step: float
    leaves: Mapping[str, LeafFactory]

    @property
    def views(self) -> list[tuple[float, float]]:
        """Look-around head (yaw, pitch) views in radians."""
        return scan_views(self.yaws, self.pitches)


def _bindings(yaws: tuple[float, ...], pitches: tuple[float, ...], step: float,
              turn_step: float, dead_band: float, forget_after: float, avoid_range: float,
              confirm: int, misses: int, properties: tuple[str, ...], prune: bool,
              explore_turn: float, sharp_turn: float = 0.0,
              window: float = 0.0, track: float = 0.0) -> dict[str, LeafFactory]:
    return {
        "LookAround": partial(LookAround, yaws=list(yaws), pitches=list(pitches)),
        "Detect": partial(Detect, forget_after=forget_after),
        "EstimateLocation": partial(EstimateLocation, prune=prune, properties=list(properties),
                                    window=window, track=track),
        "AtTarget": partial(AtTarget, confirm=confirm, misses=misses),
        "CorrectOrientation": partial(CorrectOrientation, step=turn_step, dead_band=dead_band,
                                      sharp_turn=sharp_turn),
        "FollowRoute": FollowRoute,
        "StepForward": partial(StepForward, step=step),
        "ObstacleAvoid": partial(ObstacleAvoid, range=avoid_range),
        "Explore": partial(Explore, turn=explore_turn),
        "Stop": Stop,
    }


NAO_YAWS = (-60.0, -30.0, 0.0, 30.0, 60.0)
NAO_PROPERTIES = (*DEFAULT_PROPERTIES, "bearing")
"""With the Nao's wide scan the heading-free bearing residual helps: on 40 random lounge poses
near the route the 90th percentile of the location error fell from 0.67 m to 0.45 m. With the
Pioneer's two cameras it did not (0.53 m either way on the elevator), so it keeps the thesis'
covariances."""
NAO_PITCHES = (-10.0, 10.0)
PIONEER_PRUNE = False
"""The Pioneer estimates every 5 cm, and the section 5.3.2 chain (candidates near the last
estimate) locked behind it: on the lounge the estimate stayed 2-3 m behind the robot for 200
ticks while it saw enough of those locations' objects to keep the chain, and the robot passed
beside the target (6 of 100 runs). Searching all locations every time reached all six (and 29
of the first 30); matching all of a path's models costs a few ms with one merged index. The
Nao, estimating once per 25 cm step after a full look-around, keeps the thesis' pruning."""

PIONEER_WINDOW = 1.5
"""Metres: when the Pioneer prunes (a map of places, trees/go_to.yaml), its next candidates lie
within 1.5 m of its last estimate. Its two forward cameras facing the corridor wall between
two doorways 2 m apart saw the same name plates from both; with the whole neighbourhood to
choose from the estimate jumped to the wrong door, the route turned into the wall there and
6 of 20 runs gave up after ten evasions in a row. (The Nao looks around: the whole
neighbourhood, 20 of 20.)"""
PIONEER_TRACK = 0.3
"""Metres, the standard error of a location estimate for the odometry track that gates the
Pioneer's candidates when it prunes (``vtm_bt.localisation.tracking``). Walking into a room at
the heading taught at its door, its two forward cameras went on seeing the door's location best
for a metre and more (the route, steered from there, kept it walking that way), and it passed
beside the room's place; facing the corridor wall its estimate jumped to the next doorway."""
PIONEER_SHARP_TURN = 45.0
"""Degrees: a larger correction is turned on the spot, not 5 degrees per 5 cm step (which
needs about 0.9 m to come round a right angle): corners and junctions between paths."""

EMBODIMENTS: dict[str, Embodiment] = {
    "nao": Embodiment("nao", NAO, NAO_YAWS, NAO_PITCHES, 0.25, _bindings(
        NAO_YAWS, NAO_PITCHES, step=0.25, turn_step=0.0, dead_band=0.0, forget_after=0.0,
        avoid_range=0.4, confirm=2, misses=0, properties=NAO_PROPERTIES, prune=True,
        explore_turn=45.0)),
    "pioneer": Embodiment("pioneer", PIONEER, (0.0,), (0.0,), 0.05, _bindings(
        (0.0,), (0.0,), step=0.05, turn_step=5.0, dead_band=5.0, forget_after=1.0,
        avoid_range=0.5, confirm=4, misses=6, properties=DEFAULT_PROPERTIES,
        prune=PIONEER_PRUNE, explore_turn=30.0, sharp_turn=PIONEER_SHARP_TURN,
        window=PIONEER_WINDOW, track=PIONEER_TRACK)),
}

REGISTRIES: dict[str, Registry] = {n: e.leaves for n, e in EMBODIMENTS.items()}


def with_leaf_options(options: Mapping[str, Mapping[str, object]] | None
                      ) -> dict[str, Registry]:
    """The registries with some leaves' defaults changed, for every embodiment.

    Args:
        options: leaf name -> {parameter: value}, e.g. ``{"EstimateLocation": {"method":
            "most-matches"}}`` (the experiments' baselines). A tree file that sets the
            parameter itself still wins.

    Raises:
        KeyError: a leaf name no embodiment binds.
    """
    if not options:
        return dict(REGISTRIES)
    known = {leaf for registry in REGISTRIES.values() for leaf in registry}
    unknown = sorted(set(options) - known)
    if unknown:
        raise KeyError(f"unknown leaves {unknown}; expected some of {sorted(known)}")
    return {name: {leaf: partial(factory, **options[leaf]) if leaf in options else factory
                   for leaf, factory in registry.items()}
            for name, registry in REGISTRIES.items()}


def embodiment(name: str) -> Embodiment:
    """The embodiment called ``name``.

    Raises:
        KeyError: naming the known embodiments.
    """
    try:
        return EMBODIMENTS[name]
    except KeyError:
        raise KeyError(f"unknown embodiment {name!r}; expected one of {sorted(EMBODIMENTS)}") \
            from None
