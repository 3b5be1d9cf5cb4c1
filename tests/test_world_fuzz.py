"""Seeded fuzzing of the world loader: mutated copies of the shipped worlds either load to a
bounded world or fail with one InputError on one line that starts with the file's name; never
another exception, never a hang (hypothesis is not installed, so the mutator is numpy's seeded
default_rng)."""

from __future__ import annotations

import re
import signal
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from vtm_bt.errors import InputError
from vtm_bt.geometry import box_corners
from vtm_bt.world.loader import MAX_LENGTH_M, MAX_LOCATIONS, load_world
from vtm_bt.world.route import field_candidates
from vtm_bt.world.spec import WorldSpec

SHIPPED = sorted((Path(__file__).parents[1] / "worlds").glob("*.yaml"))
TEXTS = [path.read_text(encoding="utf-8") for path in SHIPPED]
CASES = 400
SECONDS = 2.0  # the most CPU time one case may take (this process's, whatever else runs)
HANG_S = 30.0  # wall time after which a case is a hang
NUMBER = re.compile(r"(?<![\w.])-?\d+(\.\d+)?(?![\w.])")
VALUE = re.compile(r"(?<=: )[^\n#]+|(?<=- )[^\n#]+")  # what follows a key or a list dash
KEY = re.compile(r"[a-z_]+(?=:)")
NUMBERS = [".nan", ".inf", "-.inf", "-1", "0", "-0.0", "1e308", "1.0e+308", "-1.0e+308", "1e6",
           "1.0e+4", "0.0001", "1.0e-300", "123456789012345678901234567890", "1", "2.5", "361"]
VALUES = ["[1, 2]", "[]", "{}", "{a: 1}", "'text'", "''", "null", "yes", "[[[[1]]]]", "[1, 2, 3]",
          "{kind: image, path: nowhere.png}", "!!binary aGVsbG8=", "2020-01-01", "&a 1", "*a"]
KEYS = ["walls", "landmarks", "obstacles", "paths", "route", "target", "field", "box", "segment",
        "kind", "seed", "nme", "sise", "<<", "starts", "locations", "velocity", "height"]
CHARACTERS = ["\x00", "\x01", "\x07", "\x08", "\t", "\r", "\x1b", "\x7f", "\x85", "\ufeff",
              "\u2028", "\ufffe", "\xa0", "\u200b", '"', "'", "[", "{", "#", ":", "&", "*", "|"]


def _lines(text: str, rng: np.random.Generator, edit: Callable[[list[str], int], None]) -> str:
    """``text`` after ``edit`` changed its lines at a random index."""
    lines = text.split("\n")
    edit(lines, int(rng.integers(len(lines))))
    return "\n".join(lines)


def _delete(text: str, rng: np.random.Generator) -> str:
    return _lines(text, rng, lambda lines, i: lines.pop(i))


def _duplicate(text: str, rng: np.random.Generator) -> str:
    return _lines(text, rng, lambda lines, i: lines.insert(i, lines[i]))


def _swap(text: str, rng: np.random.Generator) -> str:
    def swap(lines: list[str], i: int) -> None:
        j = int(rng.integers(len(lines)))
        lines[i], lines[j] = lines[j], lines[i]
    return _lines(text, rng, swap)


def _indent(text: str, rng: np.random.Generator) -> str:
    def indent(lines: list[str], i: int) -> None:
        lines[i] = lines[i][2:] if rng.random() < 0.5 else "  " + lines[i]
    return _lines(text, rng, indent)


def _replace(text: str, rng: np.random.Generator, pattern: re.Pattern[str],
             choices: list[str]) -> str:
    """One match of ``pattern`` (if any) replaced by one of ``choices``."""
    found = list(pattern.finditer(text))
    if not found:
        return text
    match = found[int(rng.integers(len(found)))]
    return text[:match.start()] + choices[int(rng.integers(len(choices)))] + text[match.end():]


def _number(text: str, rng: np.random.Generator) -> str:
    return _replace(text, rng, NUMBER, NUMBERS)


def _scale(text: str, rng: np.random.Generator) -> str:
    """One number multiplied by -1, 0.01, 10 or 1000: still YAML, often a valid world."""
    found = list(NUMBER.finditer(text))
    if not found:
        return text
    match = found[int(rng.integers(len(found)))]
    value = float(match.group()) * [-1.0, 0.01, 10.0, 1000.0][int(rng.integers(4))]
    return text[:match.start()] + repr(value) + text[match.end():]


def _value(text: str, rng: np.random.Generator) -> str:
    return _replace(text, rng, VALUE, VALUES)


def _key(text: str, rng: np.random.Generator) -> str:
    return _replace(text, rng, KEY, KEYS)


def _character(text: str, rng: np.random.Generator) -> str:
    at = int(rng.integers(len(text) + 1))
    return text[:at] + CHARACTERS[int(rng.integers(len(CHARACTERS)))] + text[at:]


def _truncate(text: str, rng: np.random.Generator) -> str:
    return text[:int(rng.integers(len(text) + 1))]


def _repeat(text: str, rng: np.random.Generator) -> str:
    """A stretch of lines written many times over (huge lists, many keys)."""
    lines = text.split("\n")
    i = int(rng.integers(len(lines)))
    block = lines[i:i + int(rng.integers(1, 6))]
    lines[i:i] = block * int(rng.integers(2, 400))
    return "\n".join(lines)


MUTATIONS = [_delete, _duplicate, _swap, _indent, _number, _number, _scale, _scale, _scale,
             _value, _value, _key, _character, _truncate, _repeat]


def mutated(seed: int) -> str:
    """A shipped world's text after one to three mutations, all chosen by ``seed``."""
    rng = np.random.default_rng(seed)
    text = TEXTS[seed % len(TEXTS)]
    for _ in range(int(rng.integers(1, 4))):
        if text:
            text = MUTATIONS[int(rng.integers(len(MUTATIONS)))](text, rng)
    return text


@contextmanager
def deadline(seconds: float) -> Iterator[None]:
    """Raise TimeoutError after ``seconds`` (where SIGALRM exists), so a hang fails the case."""
    if not hasattr(signal, "setitimer"):
        yield
        return

    def expire(signum: int, frame: object) -> None:
        raise TimeoutError(f"still loading after {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def assert_bounded(world: WorldSpec) -> None:
    """What a loaded world promises the simulator, the renderer and teaching: a bounded size
    with everything inside it, and a bounded number of training locations."""
    assert max(world.size) <= MAX_LENGTH_M
    points = [wall.points for wall in world.walls]
    points += [lm.segment if lm.kind == "segment" else box_corners(lm.center, lm.size, lm.angle)
               for lm in world.landmarks]
    points += [np.reshape(ob.center, (1, 2)) for ob in world.obstacles]
    points += [np.array([[world.start.x, world.start.y]])]
    points += [path.route for path in world.paths.values()]
    everything = np.concatenate(points)
    assert np.all(everything >= -1e-6) and np.all(everything <= np.array(world.size) + 1e-6)
    assert sum(len(path.locations) if path.locations is not None else field_candidates(path)
               for path in world.paths.values()) <= MAX_LOCATIONS


@pytest.mark.parametrize("seed", range(CASES))
def test_a_mutated_world_loads_or_fails_with_one_line(seed: int, tmp_path: Path) -> None:
    path = tmp_path / "fuzzed.yaml"
    path.write_text(mutated(seed), encoding="utf-8", newline="")
    started = time.process_time()
    try:
        with deadline(HANG_S):
            world = load_world(path)
    except InputError as error:
        message = str(error)
        assert message.startswith(f"{path}:"), message
        assert len(message.splitlines()) == 1, message
    else:
        assert isinstance(world, WorldSpec)
        assert_bounded(world)
    assert time.process_time() - started < SECONDS


def test_the_mutations_are_reproducible_and_mostly_refused(tmp_path: Path) -> None:
    assert mutated(7) == mutated(7)
    refused = 0
    for seed in range(40):
        path = tmp_path / f"{seed}.yaml"
        path.write_text(mutated(seed), encoding="utf-8", newline="")
        try:
            load_world(path)
        except InputError:
            refused += 1
    assert 10 <= refused < 40  # the mutator hits both sides
