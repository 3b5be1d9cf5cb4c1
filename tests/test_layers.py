"""Layers that point one way, read from the sources' imports.

The numerical core (vision, mapping, localisation, control) at the bottom; the world, the
drivers and the leaves above it; the embodiments' bindings above the leaves; the front ends
(runner, teaching, drawing, debugger, harness, servers, experiments, command line) on top.
"""

from __future__ import annotations

import ast
import graphlib
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

FRONT = {"vtm_bt.runner", "vtm_bt.trace", "vtm_bt.report", "vtm_bt.teaching", "vtm_bt.jobs",
         "vtm_bt.drawing", "vtm_bt.debugger", "vtm_bt.replay", "vtm_bt.testing", "vtm_bt.serve",
         "vtm_bt.experiments", "vtm_bt.cli", "vtm_bt.progress", "vtm_bt.images",
         "vtm_bt.recording"}
LAYERS: list[set[str]] = [
    {"vtm_bt", "vtm_bt.errors", "vtm_bt.geometry", "vtm_bt.keys", "vtm_bt.robots",
     "vtm_bt.yaml_source", "vtm_bt.shipped", "vtm_bt.outputs"},
    {"vtm_bt.vision"},
    {"vtm_bt.world"},  # the world file's data and the simulator
    {"vtm_bt.mapping"},  # reads the world file's path description (vtm_bt.world.spec)
    {"vtm_bt.localisation", "vtm_bt.control"},
    {"vtm_bt.protocols"},
    {"vtm_bt.drivers"},
    {"vtm_bt.trees"},
    {"behaviours"},
    {"vtm_bt.embodiment"},
    FRONT,
]
"""Each unit may import its own layer and the layers before it, never one after it."""

CORE = ("vtm_bt.vision", "vtm_bt.mapping", "vtm_bt.localisation", "vtm_bt.control")


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def unit(module: str) -> str:
    """The package or top-level module a module belongs to: vtm_bt.vision.detector ->
    vtm_bt.vision, behaviours.motion -> behaviours."""
    parts = module.split(".")
    return parts[0] if parts[0] == "behaviours" else ".".join(parts[:2])


def imports() -> dict[str, set[str]]:
    """Module -> the project modules it imports (anywhere in the file)."""
    sources = [*ROOT.glob("vtm_bt/**/*.py"), *ROOT.glob("behaviours/*.py")]
    known = {module_name(p) for p in sources}
    found: dict[str, set[str]] = {}
    for path in sources:
        targets: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                for a in node.names:  # `from vtm_bt import keys` imports vtm_bt.keys
                    sub = f"{node.module}.{a.name}"
                    targets.add(sub if sub in known else node.module)
        found[module_name(path)] = {t for t in targets if t.split(".")[0] in ("vtm_bt",
                                                                              "behaviours")}
    return found


def rank(name: str) -> int:
    for i, layer in enumerate(LAYERS):
        if unit(name) in layer:
            return i
    raise AssertionError(f"{name} is in no layer: add its package to LAYERS")


def test_every_import_points_down() -> None:
    wrong = [f"{m} (layer {rank(m)}) imports {t} (layer {rank(t)})"
             for m, targets in sorted(imports().items()) for t in sorted(targets)
             if rank(t) > rank(m)]
    assert not wrong, "\n".join(wrong)


def test_no_import_cycle_between_packages() -> None:
    graph: dict[str, set[str]] = {}
    for module, targets in imports().items():
        graph.setdefault(unit(module), set()).update(unit(t) for t in targets
                                                     if unit(t) != unit(module))
    graph.pop("vtm_bt", None)
    for targets in graph.values():
        targets.discard("vtm_bt")
    try:
        tuple(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as error:
        pytest.fail(f"import cycle between packages: {error.args[1]}")


def test_the_core_loads_neither_py_trees_pymunk_nor_drivers() -> None:
    code = (
        "import importlib, pkgutil, sys\n"
        f"for name in {CORE!r}:\n"
        "    package = importlib.import_module(name)\n"
        "    for info in pkgutil.walk_packages(package.__path__, name + '.'):\n"
        "        importlib.import_module(info.name)\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('py_trees', 'pymunk')\n"
        "             or m.startswith(('vtm_bt.drivers', 'vtm_bt.world.physics', 'behaviours')))\n"
        "print(','.join(bad))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, check=True)
    assert done.stdout.strip() == ""


def test_servers_do_not_import_the_client_drivers() -> None:
    served = {t for m, targets in imports().items() if unit(m) == "vtm_bt.serve"
              for t in targets if unit(t) == "vtm_bt.drivers"}
    assert served <= {"vtm_bt.drivers.sim", "vtm_bt.drivers.base"}


def test_every_leaf_update_is_short() -> None:
    long = []
    for path in ROOT.glob("behaviours/*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef) and node.name == "update":
                lines = node.end_lineno - node.lineno + 1
                if lines > 40:
                    long.append(f"{path.name}:{node.lineno} update() has {lines} lines")
    assert not long, "\n".join(long)
