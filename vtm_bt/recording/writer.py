"""``RunWriter``: what a trace holds, into a recording - shared by the live observer and the
trace conversion, so that both give the same entities for the same run.

It takes the trace's header record and tick records as dicts (the trace header contract,
docs/reports.md): per tick the node statuses, the blackboard changes, the true and odometry
poses and trajectories, the estimated location and the heading correction.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from vtm_bt import keys
from vtm_bt.embodiment.profiles import EMBODIMENTS
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.recording import entities as ent
from vtm_bt.recording.columns import ColumnBuffer
from vtm_bt.recording.layout import blueprint
from vtm_bt.recording.scene import log_scene, obstacle_outline
from vtm_bt.recording.sdk import close_stream, open_stream, rerun
from vtm_bt.world.spec import Obstacle, WorldSpec

TRAIL_STEP = 0.02
"""A trajectory gets a new point when the pose moved this far (metres) from its last one."""

ARROW = 0.25
"""Length of the robot's heading arrow, metres."""


class RunWriter:
    """A recording of one run, written to a file as it goes.

    Args:
        file: the .rrd file (created or replaced).
        header: the trace's header record (``kind: header``).
        world: the world, for the top view's scene and its upright y (None: no scene).
        taught: the taught map, for the field and the estimated locations' places.
    """

    def __init__(self, file: str, header: dict[str, Any], world: WorldSpec | None,
                 taught: TaughtMap | None) -> None:
        self.rr = rerun()
        self.stream = open_stream(file)
        self.height = float(world.size[1]) if world is not None else 0.0
        self.uids = {n["path"]: int(n["uid"]) for n in header["tree"]["nodes"]}
        self.places = {loc.index: loc.pose for loc in taught.locations} if taught else {}
        self.trails: dict[str, list[tuple[float, float]]] = {"true": [], "odometry": []}
        self.shown: dict[str, list[float]] = {}
        self.columns = ColumnBuffer(self.rr, self.stream)
        self.closed = False
        self._static(header, world, taught)

    def top(self, points: Sequence[tuple[float, float]] | np.ndarray) -> np.ndarray:
        """World (x, y) points, metres, as top-view points (y flipped, see ``entities``)."""
        xy = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.column_stack([xy[:, 0], self.height - xy[:, 1]])

    def _static(self, header: dict[str, Any], world: WorldSpec | None,
                taught: TaughtMap | None) -> None:
        rr, log = self.rr, self.stream.log
        emb = EMBODIMENTS.get(header["tree"].get("embodiment"))
        self.stream.send_blueprint(blueprint(rr, [m.name for m in emb.robot.cameras]
                                             if emb is not None else []))
        log("run", rr.TextDocument("```json\n" + json.dumps(header, indent=1) + "\n```",
                                   media_type="text/markdown"), static=True)
        for n in header["tree"]["nodes"]:
            label = f"{n['path']} (#{n['uid']})"
            log(ent.node(int(n["uid"])), rr.SeriesLines(names=label),
                rr.AnyValues(path=n["path"], name=n["name"], type=n["type"]), static=True)
        if world is not None:
            path = None
            if header.get("map"):
                path = world.paths.get(header["map"]["path"])
            log_scene(rr, self.stream, self.top, world, path, taught)

    def at(self, tick: int, time: float) -> None:
        """Put what follows at this tick and this robot time (seconds)."""
        self.stream.set_time(ent.TICK, sequence=tick)
        self.stream.set_time(ent.ROBOT_TIME, duration=time)

    def tick(self, record: dict[str, Any], distances: Sequence[float] | None = None) -> None:
        """Log one tick record; ``distances``: the estimate's best few distances when the
        caller knows them (live), else the winner's from the record."""
        rr, log = self.rr, self.stream.log
        tick, time = int(record["tick"]), float(record["time"])
        self.at(tick, time)
        for path, status in record["statuses"].items():
            uid = self.uids.get(path)
            if uid is not None:
                self.columns.add(ent.node(uid), "status", tick, time, status)
        changed = record.get("changed") or {}
        for key, value in changed.items():
            self.columns.add(self.key_entity(key), "text", tick, time,
                             f"{key} = {json.dumps(value)}")
        for kind in ("true", "odometry"):
            pose = record.get("true_pose" if kind == "true" else "odometry")
            if pose is not None:
                self._pose(kind, pose)
        if keys.ESTIMATE in changed:
            self._estimate(changed[keys.ESTIMATE], distances)
        correction = changed.get(keys.CORRECTION)
        if isinstance(correction, int | float):
            log(ent.CORRECTION, rr.Scalars(math.degrees(correction)))

    def key_entity(self, key: str) -> str:
        """The entity of a blackboard key: ``/nav/steps`` -> ``tree/blackboard/nav/steps``."""
        parts = [self.rr.escape_entity_path_part(p) for p in key.strip("/").split("/") if p]
        return "/".join([ent.BLACKBOARD, *parts])

    def _pose(self, kind: str, pose: Sequence[float]) -> None:
        """The robot's pose ([x, y, heading deg]) when it changed, and its trajectory."""
        x, y, deg = (float(v) for v in pose)
        last = self.shown.get(kind)
        if last is not None and max(abs(x - last[0]), abs(y - last[1])) < 1e-3 \
                and abs(deg - last[2]) < 0.1:
            return
        self.shown[kind] = [x, y, deg]
        rr, log = self.rr, self.stream.log
        ahead = (x + ARROW * math.cos(math.radians(deg)), y + ARROW * math.sin(math.radians(deg)))
        origin, tip = self.top([(x, y), ahead])
        log(ent.ROBOT[kind], rr.Arrows2D(origins=[origin], vectors=[tip - origin],
                                         colors=ent.POSE_COLOR[kind], radii=0.02,
                                         labels=[kind]))
        trail = self.trails[kind]
        if not trail or math.dist(trail[-1], (x, y)) >= TRAIL_STEP:
            trail.append((x, y))
            if len(trail) > 1:
                log(ent.TRAJECTORY[kind], rr.LineStrips2D([self.top(trail)],
                                                          colors=ent.POSE_COLOR[kind],
                                                          radii=0.01))

    def _estimate(self, summary: Any, distances: Sequence[float] | None) -> None:
        rr, log = self.rr, self.stream.log
        location = summary.get("location") if isinstance(summary, dict) else None
        if distances is None:
            distance = summary.get("distance") if isinstance(summary, dict) else None
            distances = [distance] if isinstance(distance, int | float) else []
        for rank, distance in enumerate(distances[:ent.BEST_FEW], start=1):
            if math.isfinite(distance):
                log(f"{ent.DISTANCES}/rank{rank}", rr.Scalars(float(distance)))
        place = self.places.get(location) if location is not None else None
        if place is None:
            log(ent.ESTIMATE, rr.Clear(recursive=False))
            return
        log(ent.ESTIMATE, rr.Points2D(self.top([(place.x, place.y)]), radii=0.06,
                                      colors=ent.ESTIMATE_COLOR, labels=[f"location {location}"]))

    def people(self, movers: Sequence[Obstacle]) -> None:
        """The moving obstacles (people) where they are now."""
        self.stream.log(ent.PEOPLE, self.rr.LineStrips2D(
            [self.top(obstacle_outline(o)) for o in movers], colors=ent.MOVING, radii=0.02))

    def close(self) -> None:
        """Flush and close the file (idempotent)."""
        if not self.closed:
            self.closed = True
            try:
                self.columns.flush()
            finally:
                close_stream(self.stream)
