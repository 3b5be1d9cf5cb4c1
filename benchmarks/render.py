"""Benchmark of the synthetic camera (and, when present, of the range sensors).

Renders 640x480 frames of the lounge world (worlds/lounge.yaml) or, when that world or its
loader is not there, of a synthetic cluttered room of about 30 surfaces built here, from several
poses, and prints the median milliseconds per frame.

    python benchmarks/render.py [--frames 40] [--repeats 5] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vtm_bt.geometry import Pose  # noqa: E402
from vtm_bt.robots import NAO, RobotSpec  # noqa: E402
from vtm_bt.world.camera import Renderer, camera_view  # noqa: E402
from vtm_bt.world.spec import Landmark, Obstacle, Texture, Wall, WorldSpec  # noqa: E402


def cluttered_room() -> WorldSpec:
    """A 10 x 8 m room with a partition, 14 posters, 3 textured boxes and 4 obstacles."""
    outline = np.array([[0, 0], [10, 0], [10, 8], [0, 8], [0, 0]], dtype=float)
    walls = (Wall(outline, Texture("plain", shade=200)),
             Wall(np.array([[6.0, 8.0], [6.0, 5.0]]), Texture("plain", shade=170)))
    posters = []
    for i in range(14):
        side, k = divmod(i, 4)
        a = 1.0 + 2.2 * k
        segment = {0: [[a, 0.01], [a + 1.0, 0.01]], 1: [[9.99, a], [9.99, a + 0.8]],
                   2: [[a + 1.0, 7.99], [a, 7.99]], 3: [[0.01, a + 0.8], [0.01, a]]}[side]
        posters.append(Landmark(f"poster{i}", "segment", 0.2 + 0.05 * k, 1.0 + 0.1 * k,
                                Texture("procedural", seed=100 + i),
                                segment=np.array(segment, dtype=float)))
    boxes = [Landmark(f"box{i}", "box", 0.0, 0.5 + 0.2 * i, Texture("procedural", seed=200 + i),
                      center=np.array(c, dtype=float), size=np.array(s, dtype=float), angle=a)
             for i, (c, s, a) in enumerate([((3.0, 2.0), (2.0, 0.9), 0.0),
                                            ((7.5, 3.0), (1.0, 1.0), 0.4),
                                            ((2.0, 6.0), (1.2, 0.6), -0.3)])]
    obstacles = (Obstacle("circle", np.array([5.0, 4.0]), radius=0.3),
                 Obstacle("circle", np.array([8.0, 6.5]), radius=0.25, height=1.0),
                 Obstacle("box", np.array([4.5, 6.5]), size=np.array([0.6, 0.6]), angle=0.5),
                 Obstacle("box", np.array([8.5, 1.2]), size=np.array([0.8, 0.4]), height=0.8))
    return WorldSpec("cluttered", (10.0, 8.0), 2.5, 7, 1.0, walls, (*posters, *boxes),
                     obstacles, Pose(1.0, 1.0, 0.0), {})


def load_benchmark_world() -> tuple[WorldSpec, str]:
    """The lounge world if it and its loader exist, else the synthetic cluttered room."""
    lounge = ROOT / "worlds" / "lounge.yaml"
    try:
        from vtm_bt.world.loader import load_world
    except ImportError:
        return cluttered_room(), "synthetic cluttered room (no vtm_bt.world.loader)"
    if not lounge.exists():
        return cluttered_room(), "synthetic cluttered room (no worlds/lounge.yaml)"
    return load_world(lounge), str(lounge.relative_to(ROOT))


def poses(world: WorldSpec, n: int = 8) -> list[Pose]:
    """n poses on an ellipse inside the world, looking in turn at every direction."""
    sx, sy = world.size
    return [Pose(sx / 2 + 0.3 * sx * math.cos(a), sy / 2 + 0.3 * sy * math.sin(a),
                 a + math.radians(100) + k * math.pi / 3)
            for k, a in enumerate(np.linspace(0.0, 2 * math.pi, n, endpoint=False))]


def median_ms(action: Callable[[], object], calls: int, repeats: int) -> float:
    """Median over ``repeats`` runs of the mean milliseconds per call of ``action``."""
    action()
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            action()
        runs.append((time.perf_counter() - start) * 1e3 / calls)
    return statistics.median(runs)


def surface_count(world: WorldSpec) -> int:
    """Vertical faces the renderer intersects: wall segments, posters, box faces, obstacles."""
    walls = sum(len(w.points) - 1 for w in world.walls)
    marks = sum(4 if m.kind == "box" else 1 for m in world.landmarks)
    obstacles = sum(4 if o.kind == "box" else 1 for o in world.obstacles)
    return walls + marks + obstacles


def render_rows(world: WorldSpec, frames: int, repeats: int) -> list[tuple[str, float]]:
    start = time.perf_counter()
    plain = Renderer(world)
    rows = [("Renderer() build (textures + atlas)", (time.perf_counter() - start) * 1e3)]
    views = [camera_view(p, NAO.cameras[0], yaw, 0.0)
             for p in poses(world) for yaw in (-0.5, 0.0, 0.5)]
    cycle = iter(range(10**9))

    def frame(renderer: Renderer) -> Callable[[], object]:
        return lambda: renderer.render(views[next(cycle) % len(views)])

    rows.append(("render 640x480, no noise", median_ms(frame(plain), frames, repeats)))
    noisy = Renderer(world, noise_std=3.0, seed=1)
    rows.append(("render 640x480, noise_std 3", median_ms(frame(noisy), frames, repeats)))
    mover = Obstacle("circle", np.array(world.size) / 2, radius=0.3,
                     velocity=np.array([0.1, 0.0]))
    rows.append(("render 640x480, one mover",
                 median_ms(lambda: plain.render(views[next(cycle) % len(views)], [mover]),
                           frames, repeats)))
    return rows


def range_rows(world: WorldSpec, robot: RobotSpec, frames: int,
               repeats: int) -> list[tuple[str, float | None]]:
    """Time of reading all range sensors once, through the sim driver or the physics space."""
    try:
        from vtm_bt.drivers.sim import SimDriver
    except ImportError:
        SimDriver = None  # noqa: N806
    if SimDriver is not None:
        try:
            driver = SimDriver(world, robot)
        except TypeError as error:
            return [(f"SimDriver.ranges() skipped ({error})", None)]
        return [("SimDriver.ranges()", median_ms(driver.ranges, frames, repeats))]
    try:
        from vtm_bt.world.physics import PhysicsWorld
        from vtm_bt.world.ranges import read_ranges
    except ImportError:
        return [("range sensors skipped (no vtm_bt.drivers.sim / world.physics)", None)]
    physics = PhysicsWorld(world, robot)
    pose = poses(world, 1)[0]
    return [("read_ranges() (physics, no SimDriver)",
             median_ms(lambda: read_ranges(physics, pose, robot.ranges), frames, repeats))]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=40, help="frames per timed run")
    parser.add_argument("--repeats", type=int, default=5, help="timed runs (median is shown)")
    parser.add_argument("--json", type=Path, help="also write the numbers here")
    args = parser.parse_args(argv)
    world, name = load_benchmark_world()
    rows = render_rows(world, args.frames, args.repeats)
    rows += range_rows(world, NAO, args.frames, args.repeats)
    print(f"world: {name}, {surface_count(world)} surfaces; median of {args.repeats} runs "
          f"x {args.frames} calls")
    print(f"{'what':<48} {'ms':>8}")
    for what, ms in rows:
        print(f"{what:<48} {'-' if ms is None else f'{ms:8.2f}':>8}")
    if args.json:
        args.json.write_text(json.dumps({"world": name, "surfaces": surface_count(world),
                                         "ms": dict(rows)}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
