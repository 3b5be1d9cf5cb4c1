"""The shared YAML reader: located mappings and lists, syntax errors, refused aliases and keys."""

from __future__ import annotations

import math
import time

import pytest

from vtm_bt.errors import InputError
from vtm_bt.yaml_source import LocatedDict, LocatedList, RepeatedKeyError, load, value_line

TEXT = """\
# a comment
name: demo
size: [6.0, 4]
walls:
  - points: [[0, 0], [1, 0]]
  -
    points:
      - [0, 1]
      - [1, 1]
flags: {lit: true, unset: ~, day: 2024-05-01, quoted: '1.5'}
"""

#: Nine levels of nine aliases each: 9**9 strings if expanded, about 340 bytes as text.
BILLION_LAUGHS = "".join(
    f"{name}: &{name} [{','.join([f'*{prev}' if prev else 'lol'] * 9)}]\n"
    for prev, name in zip([None, *"abcdefgh"], "abcdefghi", strict=True))


def test_keys_and_items_remember_their_lines() -> None:
    doc = load(TEXT, "t.yaml")
    assert isinstance(doc, LocatedDict) and doc.line == 2
    assert doc.key_lines == {"name": 2, "size": 3, "walls": 4, "flags": 10}
    assert doc.line_of("walls") == 4 and doc.line_of("nothing") is None
    walls = doc["walls"]
    assert isinstance(walls, LocatedList)
    # an item is where its value starts: the second mapping at its first key, below the "-"
    assert (walls.line, walls.item_lines) == (5, [5, 7])
    assert walls[1].line == 7
    assert walls[1]["points"].item_lines == [8, 9]
    assert walls.line_of(1) == 7 and walls.line_of(2) is None
    assert value_line(doc, "walls") == 5  # a block list starts below its key
    assert value_line(doc, "name") == 2
    assert value_line(walls, 1) == 7
    below = load("radius:\n  -1\n", "t.yaml")
    assert (below.line_of("radius"), value_line(below, "radius")) == (1, 2)
    assert value_line({"a": 1}, "a") is None


def test_scalars_are_converted_by_the_core_schema() -> None:
    doc = load(TEXT, "t.yaml")
    assert doc == {"name": "demo", "size": [6.0, 4],
                   "walls": [{"points": [[0, 0], [1, 0]]}, {"points": [[0, 1], [1, 1]]}],
                   "flags": {"lit": True, "unset": None, "day": "2024-05-01",
                             "quoted": "1.5"}}
    assert isinstance(doc["size"][1], int)
    assert load("", "t.yaml") is None
    assert load("# only a comment\n", "t.yaml") is None
    assert load("42\n", "t.yaml") == 42


@pytest.mark.parametrize(("text", "value"), [
    # YAML 1.1 (PyYAML's safe_load) read these as 8, 90, True, True, 1000 and the string "1e-3"
    ("010", 10), ("1:30", "1:30"), ("yes", "yes"), ("on", "on"), ("1_000", "1_000"),
    ("1e-3", 0.001), ("-2.5E+2", -250.0), (".5", 0.5), ("5.", 5.0),
    ("0o17", 15), ("0x1F", 31), ("0b11", "0b11"), ("-7", -7), ("+7", 7),
    ("true", True), ("FALSE", False), ("~", None), ("Null", None),
    (".inf", math.inf), ("-.Inf", -math.inf), ("'010'", "010")])
def test_plain_scalars_follow_yaml_1_2_not_1_1(text: str, value: object) -> None:
    got = load(f"a: {text}\n", "t.yaml")["a"]
    assert got == value and type(got) is type(value)


def test_nan_reads_as_nan_for_the_range_checks_to_refuse() -> None:
    assert math.isnan(load("a: .nan\n", "t.yaml")["a"])


def test_syntax_error_names_its_line() -> None:
    with pytest.raises(InputError) as caught:
        load("a: 1\nb: [1, 2\nc: 3\n", "bad.yaml")
    assert str(caught.value).startswith("bad.yaml:line 3: valid YAML (expected ','")
    assert "while parsing a flow sequence from line 2" in str(caught.value)
    assert caught.value.source == "bad.yaml"


def test_aliases_and_anchors_are_refused_fast() -> None:
    assert len(BILLION_LAUGHS) < 400
    started = time.perf_counter()
    with pytest.raises(InputError, match=r"^lol\.yaml:line 1: .*anchor \(&a\).*aliases .*"
                                         r"are not allowed in vtm-bt files$"):
        load(BILLION_LAUGHS, "lol.yaml")
    assert time.perf_counter() - started < 0.5
    with pytest.raises(InputError, match=r"^a\.yaml:line 3: a value instead of an alias "
                                         r"\(\*x\);.* aliases \(\*name\) are not allowed"):
        load("a: 1\nb:\n  - *x\n", "a.yaml")
    with pytest.raises(InputError, match=r"^m\.yaml:line 2: .*merge key"):
        load("a: 1\n<<: {b: 2}\n", "m.yaml")


def test_repeated_and_unhashable_keys_are_refused() -> None:
    with pytest.raises(RepeatedKeyError) as caught:
        load("top:\n  - a: 1\n    b: 2\n    a: 3\n", "dup.yaml")
    error = caught.value
    assert str(error) == "dup.yaml:line 4: each key once, 'a' is repeated (first on line 2)"
    assert (error.key, error.line, error.first_line, error.path) == ("a", 4, 2, "top[0].a")
    assert isinstance(error, InputError)
    with pytest.raises(InputError, match=r"^k\.yaml:line 2: a plain key"):
        load("a: 1\n[1, 2]: 3\n", "k.yaml")


def test_bad_tagged_scalars_and_characters_name_the_line() -> None:
    with pytest.raises(InputError, match=r"^t\.yaml:line 2: a value that fits its tag !!int "
                                         r"\(got 'abc'\)"):
        load("a: 1\nb: !!int abc\n", "t.yaml")
    with pytest.raises(InputError, match=r"^c\.yaml:line 2: valid YAML \(unacceptable "
                                         r"character #x0007"):
        load("a: 1\nb: \x07\n", "c.yaml")
