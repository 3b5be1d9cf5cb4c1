"""Shared fixtures: a small world taught once per session, and a tree-harness factory.

- ``small_world_file`` / ``small_world``: a 4 x 3 m room, eight procedural posters low on its
  walls (0.2-1.0 m, for the Nao's camera 0.5 m up) and one straight 2 m path ``straight``
  from (0.8, 1.5) to (2.8, 1.5), with a vector field of spacing 0.4 m and width 0.4 m
  (19 training locations, 5 of them targets) so that teaching stays quick. The target circle
  (radius 0.52 m) keeps its outer target locations (0.4 m from the centre) 0.12 m inside it:
  the robot stops at the second target estimate in a row, which can come 0.1 m before such a
  location (with radius 0.45 a correct stop at location 13 ended 0.46 m from the centre).
- ``small_map``: that path taught with the Nao and SIFT (50 object models); the teaching time
  is printed (``pytest -s``) and kept in ``TEACH_SECONDS`` (27-29 s on 2 shared cores).
- ``small_map_file``: the same map written to a file, for the command line.
- ``harness``: a factory ``harness(tree, world=None, **kwargs) -> TreeHarness`` building a tree
  (a dict in the tree-file layout, or a file) against the small world (or another world).

Why 19 locations: the section 5.3.2 pruning searches the ceil(L/4) locations nearest the last
estimate. On a three-row grid a centre location has four neighbours at one spacing, so L must
be at least 17 for the location ahead to be searched (see test_leaves.py).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import pytest

from vtm_bt.jobs import teach_map
from vtm_bt.mapping.mapfile import save_map
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.testing import TreeHarness
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import WorldSpec

TICK = 0.05
"""Simulated seconds per tick in every harness the fixture builds (tick counts depend on it)."""

SMALL_WORLD_YAML = """\
world: {name: small, size: [4, 3], wall_height: 2.5, seed: 5}
walls:
  - points: [[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]]
    texture: {kind: plain, shade: 205}
landmarks:
  - {name: s1, segment: [[0.4, 0.01], [1.2, 0.01]], bottom: 0.2, top: 0.9,
     texture: {kind: procedural, seed: 61}}
  - {name: s2, segment: [[1.6, 0.01], [2.4, 0.01]], bottom: 0.25, top: 1.0,
     texture: {kind: procedural, seed: 62}}
  - {name: s3, segment: [[2.8, 0.01], [3.6, 0.01]], bottom: 0.2, top: 0.9,
     texture: {kind: procedural, seed: 63}}
  - {name: e1, segment: [[3.99, 0.6], [3.99, 1.4]], bottom: 0.2, top: 0.9,
     texture: {kind: procedural, seed: 64}}
  - {name: e2, segment: [[3.99, 1.7], [3.99, 2.5]], bottom: 0.25, top: 1.0,
     texture: {kind: procedural, seed: 65}}
  - {name: n1, segment: [[3.6, 2.99], [2.8, 2.99]], bottom: 0.2, top: 0.9,
     texture: {kind: procedural, seed: 66}}
  - {name: n2, segment: [[2.4, 2.99], [1.6, 2.99]], bottom: 0.25, top: 1.0,
     texture: {kind: procedural, seed: 67}}
  - {name: n3, segment: [[1.2, 2.99], [0.4, 2.99]], bottom: 0.2, top: 0.9,
     texture: {kind: procedural, seed: 68}}
start: [0.8, 1.5, 0]
paths:
  straight:
    route: [[0.8, 1.5], [2.8, 1.5]]
    field: {spacing: 0.4, width: 0.4, lookahead: 0.5}
    target: {center: [2.8, 1.5], radius: 0.52}
    starts: {center: [0.8, 1.5], radius: 0.2}
"""

TEACH_SECONDS: list[float] = []
"""Wall seconds the session's teaching took (one entry once ``small_map`` was built)."""

HarnessFactory = Callable[..., TreeHarness]


@pytest.fixture(scope="session")
def small_world_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("small_world") / "small.yaml"
    path.write_text(SMALL_WORLD_YAML, encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def small_world(small_world_file: Path) -> WorldSpec:
    return load_world(small_world_file)


@pytest.fixture(scope="session")
def small_map(small_world: WorldSpec) -> TaughtMap:
    started = time.monotonic()
    taught = teach_map(small_world, None, "nao", "sift", None, quiet=True)
    TEACH_SECONDS.append(time.monotonic() - started)
    print(f"\nsmall_map: {len(taught.models)} models, {len(taught.locations)} locations "
          f"taught in {TEACH_SECONDS[-1]:.1f} s")
    return taught


@pytest.fixture(scope="session")
def small_map_file(small_map: TaughtMap, tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("small_map") / "small_nao.vtm"
    save_map(small_map, path)
    return path


@pytest.fixture
def harness(small_world: WorldSpec) -> Iterator[HarnessFactory]:
    """``harness(tree, world=None, *, taught=None, embodiment_name=None, start=None, seed=0,
    tick_period=TICK)``: a TreeHarness for a tree dict or file, on the small world by default.
    Every session it made is closed after the test (tree shut down, blackboard released)."""
    made: list[TreeHarness] = []

    def make(tree: Mapping[str, Any] | str | Path, world: WorldSpec | str | Path | None = None,
             **kwargs: Any) -> TreeHarness:
        kwargs.setdefault("tick_period", TICK)
        made.append(TreeHarness(tree, world if world is not None else small_world, **kwargs))
        return made[-1]

    yield make
    for h in made:
        h.session.close()
