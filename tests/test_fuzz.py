"""Hostile input, seeded and property-based (hypothesis): map files, every command-line option,
and ARCOS clients. Each case either works or is one clear error (exit 2, one line, no
traceback); nothing hangs, nothing already written is touched, and the served robot survives.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import socket
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vtm_bt.cli import build_parser, main
from vtm_bt.drivers.arcos import ArcosDriver
from vtm_bt.errors import InputError
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.protocols import arcos as codec
from vtm_bt.serve.arcos_server import ArcosServer

ROOT = Path(__file__).resolve().parent.parent
FUZZ = settings(max_examples=40, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])

# --- map files -------------------------------------------------------------------------------


def _members(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}


def _write(path: Path, members: dict[str, np.ndarray]) -> None:
    buffer = io.BytesIO()
    np.savez(buffer, **members)
    path.write_bytes(buffer.getvalue())


def _expect_clean(path: Path) -> None:
    started = time.process_time()  # CPU time: what other jobs on the machine do not change
    try:
        load_map(path)
    except InputError as error:
        assert str(error).startswith(str(path)) and "\n" not in str(error)
    assert time.process_time() - started < 5.0


HOSTILE = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                    st.lists(st.integers(-3, 3), max_size=4), st.dictionaries(
                        st.text(max_size=3), st.integers(), max_size=2))


@FUZZ
@given(data=st.data())
def test_fuzzed_map_headers_load_or_fail_cleanly(tmp_path_factory, small_map_file, data) -> None:
    """Random edits of the header's JSON: a key deleted, a value replaced by anything."""
    members = _members(small_map_file)
    header = json.loads(members["header"].tobytes())
    for _ in range(data.draw(st.integers(1, 4))):
        parent, key, node = None, None, header
        for _depth in range(data.draw(st.integers(1, 4))):
            if isinstance(node, dict) and node:
                step = data.draw(st.sampled_from(sorted(node)))
            elif isinstance(node, list) and node:
                step = data.draw(st.integers(0, len(node) - 1))
            else:
                break
            parent, key, node = node, step, node[step]
            if not isinstance(node, dict | list) or data.draw(st.booleans()):
                break
        if parent is None:
            continue
        if isinstance(parent, dict) and data.draw(st.booleans()):
            del parent[key]
        else:
            parent[key] = data.draw(HOSTILE)
    text = json.dumps(header, allow_nan=True)
    members["header"] = np.frombuffer(text.encode(), np.uint8)
    path = tmp_path_factory.mktemp("fuzz") / "m.vtm"
    _write(path, members)
    _expect_clean(path)


@FUZZ
@given(data=st.data())
def test_fuzzed_map_arrays_and_bytes_load_or_fail_cleanly(tmp_path_factory, small_map_file,
                                                          data) -> None:
    """Arrays replaced by other shapes and dtypes, bytes flipped, files cut short."""
    path = tmp_path_factory.mktemp("fuzz") / "m.vtm"
    kind = data.draw(st.sampled_from(["array", "flip", "truncate"]))
    if kind == "array":
        members = _members(small_map_file)
        name = data.draw(st.sampled_from(sorted(members)))
        shape = tuple(data.draw(st.lists(st.integers(0, 5), min_size=0, max_size=3)))
        dtype = data.draw(st.sampled_from([np.uint8, np.int64, np.float32, np.float64, np.bool_]))
        members[name] = np.zeros(shape, dtype)
        _write(path, members)
    else:
        raw = bytearray(small_map_file.read_bytes())
        if kind == "flip":
            for _ in range(data.draw(st.integers(1, 8))):
                raw[data.draw(st.integers(0, len(raw) - 1))] ^= 1 << data.draw(st.integers(0, 7))
        else:
            raw = raw[:data.draw(st.integers(0, len(raw) - 1))]
        path.write_bytes(bytes(raw))
    _expect_clean(path)


def test_a_zip_of_many_members_or_a_huge_header_fails_cleanly(tmp_path) -> None:
    many = tmp_path / "many.vtm"
    with zipfile.ZipFile(many, "w") as archive:
        for i in range(2000):
            archive.writestr(f"x{i}.npy", b"")
    _expect_clean(many)
    huge = tmp_path / "huge.vtm"
    _write(huge, {"header": np.frombuffer(b"[" * 100_000 + b"]" * 100_000, np.uint8)})
    _expect_clean(huge)


# --- tree files ------------------------------------------------------------------------------

TREE_FILES = sorted((ROOT / "trees").glob("*.yaml")) + sorted(
    (ROOT / "tests" / "data" / "trees").glob("*.xml"))
TOKENS = st.sampled_from(["", "-1", "0", "nan", ".inf", "1e308", "abc", "{/x}", "[]", "{}",
                          "*a", "&a", "!!python/object:os.system", "\x00", "<", '"', "\n  - "])


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzzed_tree_files_load_or_fail_cleanly(tmp_path_factory, data) -> None:
    """A shipped YAML tree or a test XML tree with random spans of its text replaced."""
    from vtm_bt.embodiment.profiles import REGISTRIES
    from vtm_bt.trees.loader import load_tree

    source = data.draw(st.sampled_from(TREE_FILES))
    text = source.read_text()
    for _ in range(data.draw(st.integers(1, 3))):
        start = data.draw(st.integers(0, len(text) - 1))
        end = min(len(text), start + data.draw(st.integers(0, 12)))
        text = text[:start] + data.draw(TOKENS) + text[end:]
    path = tmp_path_factory.mktemp("tree") / source.name
    path.write_text(text)
    started = time.process_time()
    try:
        load_tree(path, REGISTRIES)
    except InputError as error:
        assert str(error).startswith(str(path)) and "\n" not in str(error), str(error)
    assert time.process_time() - started < 5.0


@pytest.mark.parametrize("suffix", [".xml", ".yaml"])
def test_trees_nested_thousands_deep_fail_cleanly(tmp_path, suffix: str) -> None:
    from vtm_bt.embodiment.profiles import REGISTRIES
    from vtm_bt.trees.loader import load_tree

    depth = 3000
    path = tmp_path / f"deep{suffix}"
    if suffix == ".xml":
        path.write_text('<root BTCPP_format="4" embodiment="nao"><BehaviorTree ID="M">'
                        + "<Inverter>" * depth + "<AlwaysSuccess/>" + "</Inverter>" * depth
                        + "</BehaviorTree></root>")
    else:
        path.write_text("embodiment: nao\nroot: " + "{inverter: {child: " * depth
                        + "{AtTarget: {}}" + "}}" * depth + "\n")
    with pytest.raises(InputError, match="nested less deeply"):
        load_tree(path, REGISTRIES)


# --- every command-line option ---------------------------------------------------------------

BAD_VALUES = ("-1", "0", "nan", "inf", "-inf", "1e999", "abc", "", "1,2", "99999999999999999999")


def _options() -> list[tuple[list[str], argparse.Action]]:
    """(verb path, action) of every option that checks its value (a type or choices)."""
    found = []

    def walk(parser: argparse.ArgumentParser, verbs: list[str]) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, [*verbs, name])
            elif action.option_strings and (action.type is not None or action.choices):
                found.append((verbs, action))

    walk(build_parser(), [])
    return found


REQUIRED = {("run",): ["nao_navigate", "--world", "lounge", "--map", "nope.vtm"],
            ("teach",): ["lounge", "-o", "nope.vtm"],
            ("serve",): ["pioneer", "lounge"],
            ("debug",): ["nao_navigate", "--world", "lounge", "--map", "nope.vtm"],
            ("world", "show"): ["lounge", "-o", "nope.png"],
            ("world", "view"): ["lounge", "--pose", "1,1,0", "-o", "nope.png"],
            ("experiment",): ["navigation"]}


@pytest.mark.parametrize(("verbs", "action"), _options(),
                         ids=lambda v: "-".join(v) if isinstance(v, list) else v.dest)
def test_every_checked_option_refuses_bad_values_on_one_line(capsys, verbs, action) -> None:
    for value in BAD_VALUES:
        try:
            accepted = action.type(value) if action.type else value in (action.choices or ())
        except (argparse.ArgumentTypeError, ValueError, TypeError):
            accepted = None
        if accepted is not None and accepted is not False and (
                not isinstance(accepted, float) or math.isfinite(accepted)):
            continue  # a value this option takes: not a bad one for it
        argv = [*verbs, *REQUIRED.get(tuple(verbs), []), action.option_strings[-1], value]
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        err = capsys.readouterr().err
        assert exit_.value.code == 2, argv
        assert err.count("\n") == 1 and err.startswith("vtm-bt: error: argument"), (argv, err)


def test_a_command_line_error_is_one_line_in_a_fresh_process() -> None:
    done = subprocess.run([sys.executable, "-m", "vtm_bt.cli", "teach", "lounge"],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "Traceback" not in done.stderr


# --- ARCOS clients ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def arcos(small_world):
    server = ArcosServer(small_world, "127.0.0.1:0", speed=5.0, handshake_timeout=0.5)
    server.start()
    yield server
    server.close()


def _port(server: ArcosServer) -> int:
    return int(server.url.rsplit(":", 1)[1])


ARG = st.one_of(st.none(), st.integers(-0xFFFF, 0xFFFF))


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(chunks=st.lists(st.one_of(
    st.binary(max_size=40),
    st.tuples(st.integers(0, 255), ARG).map(lambda c: codec.command(*c)),
    st.just(codec.command(codec.SYNC0)), st.just(codec.command(codec.OPEN))), max_size=12),
    hang_up=st.booleans())
def test_fuzzed_arcos_clients_never_take_the_port_down(arcos, chunks, hang_up) -> None:
    with socket.create_connection(("127.0.0.1", _port(arcos))) as client:
        for chunk in [codec.command(0), codec.command(1), codec.command(2), *chunks]:
            try:
                client.sendall(chunk)
            except OSError:
                break
        if hang_up:
            client.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER,
                              b"\x01\x00\x00\x00\x00\x00\x00\x00")  # a reset, not a close


def test_after_the_fuzzing_the_served_robot_still_drives(arcos) -> None:
    driver = ArcosDriver(arcos.url, [])
    start = driver.odometry()
    driver.walk(0.1)
    deadline = time.monotonic() + 5.0
    while driver.busy() and time.monotonic() < deadline:
        time.sleep(0.02)
    assert driver.odometry().x - start.x == pytest.approx(0.1, abs=0.005)
    driver.close()
