"""The BT.CPP 4 scripting language (vtm_bt.trees.scripting).

Expected values follow BehaviorTree.CPP 4.10's tests/script_parser_test.cpp and its operators
(scripting/operators.hpp), worked out by hand; the module docstring lists where we differ.
"""

from __future__ import annotations

import dataclasses
import math
import pickle
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

from vtm_bt.trees.scripting import (
    MAX_NESTING,
    MAX_SOURCE_LENGTH,
    DictVariables,
    Script,
    ScriptError,
    Variables,
    parse,
    truthy,
)

COLORS = {"RED": 1, "BLUE": 3, "GREEN": 5}


def run(source: str, values: dict[str, Any] | None = None, enums: dict[str, int] | None = None):
    """The value of ``source`` run against ``values`` (a dict, changed in place)."""
    return parse(source).run(DictVariables({} if values is None else values), enums)


def error_of(source: str, values: dict[str, Any] | None = None, enums=None) -> ScriptError:
    """The ScriptError that parsing or running ``source`` raises."""
    with pytest.raises(ScriptError) as caught:
        run(source, values, enums)
    return caught.value


# ---------------------------------------------------------------------------------- literals


@pytest.mark.parametrize(
    ("source", "expected", "kind"),
    [
        ("628", 628, int),
        ("-628", -628, int),
        ("0x100", 256, int),
        ("0X100", 256, int),
        ("0xfF", 255, int),
        ("007", 7, int),
        ("3.14", 3.14, float),
        ("-3.14", -3.14, float),
        ("3.14e2", 314.0, float),
        ("3.14e-2", 0.0314, float),
        ("3e2", 300.0, float),
        ("3E+2", 300.0, float),
        ("3e-2", 0.03, float),
        ("'hello world '", "hello world ", str),
        ("''", "", str),
        ("true", True, bool),
        ("false", False, bool),
    ],
)
def test_literals(source: str, expected: Any, kind: type) -> None:
    result = run(source)
    assert result == expected
    assert type(result) is kind


@pytest.mark.parametrize(
    "source", ["0X100g", "0X100.", "3foo", "65.", "65.43foo", "0x", "0xG", "3e", "3e+", "65.e3"]
)
def test_malformed_numbers_are_parse_errors_at_their_column(source: str) -> None:
    error = error_of(source)
    assert error.column == 1
    assert "invalid number" in error.reason
    assert error_of(f"x := {source}").column == 6


def test_integer_literals_beyond_64_bits_are_refused() -> None:
    assert run("9223372036854775807") == 2**63 - 1
    assert "64 bits" in error_of("9223372036854775808").reason
    assert "64 bits" in error_of("0x10000000000000000").reason


def test_strings_are_single_quoted_without_escapes() -> None:
    assert run("s := 'a;b := c ? 1'; s") == "a;b := c ? 1"
    error = error_of("x := 'abc")
    assert (error.column, error.reason) == (6, "unterminated string (no closing ')")
    assert "single quotes" in error_of('"abc"').reason


def test_unknown_variable_parses_but_fails_to_run() -> None:
    script = parse("  foo")
    with pytest.raises(ScriptError) as caught:
        script.run(DictVariables())
    assert (caught.value.reason, caught.value.column) == ("variable 'foo' not found", 3)


# ---------------------------------------------------------------------------------- arithmetic


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("2 + 3", 5),
        ("2 - 3", -1),
        ("2 * 3", 6),
        ("2 + 0.5", 2.5),
        ("1.5 * 2", 3.0),
        ("5 / 2", 2.5),
        ("6 / 3", 2.0),
        ("10 + -3", 7),
        ("- -3", 3),
        ("-(3 + 2)", -5),
        ("true + true", 2),
    ],
)
def test_arithmetic(source: str, expected: float) -> None:
    result = run(source)
    assert result == expected
    assert type(result) is type(expected)  # ints stay ints, except through '/'


def test_division_by_zero_gives_ieee_values() -> None:
    assert run("1 / 0") == math.inf
    assert run("-1 / 0") == -math.inf
    assert math.isnan(run("0 / 0"))


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("5 - 2 + 1", 4),  # left-associative (BT.CPP issue 1029)
        ("10 - 3 - 2", 5),
        ("2 + 3 - 1", 4),
        ("12 / 3 / 2", 2.0),
        ("12 / 3 * 2", 8.0),
        ("2 + 3 * 4 - 1", 13),
        ("(2 + 3) * 4", 20),
        ("2 * (3 + 4)", 14),
        ("-2 * 3", -6),
        ("6 | 3 & 5", 7),  # & binds tighter than |
        ("1 | 2 ^ 3", 0),  # | and ^ share a level, left to right: (1 | 2) ^ 3 (C gives 1)
        ("1 + 2 & 3", 3),  # + binds tighter than &
        ("2 & 3 == 2", True),  # comparison binds looser than & (C gives 0)
        ("1 + 2 == 3", True),
        ("true && (6 | 0)", True),
        ("false || true && true", True),  # && binds tighter than ||
        ("false && true || true", True),
        ("!0 == 1", True),  # prefix operators bind tightest
        ("1 < 2 == 1", False),  # comparisons chain: 1 < 2 and 2 == 1
    ],
)
def test_precedence_and_associativity(source: str, expected: Any) -> None:
    assert run(source) == expected


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("y & x", 5 & 3),
        ("y | x", 5 | 3),
        ("y ^ x", 5 ^ 3),
        ("6.0 & 3", 2),
        ("~0", -1),
        ("~5", -6),
        ("~2.5", -3),  # BT.CPP truncates a real before complementing it
    ],
)
def test_bitwise_operators(source: str, expected: int) -> None:
    assert run(source, {"x": 3, "y": 5}) == expected


def test_bitwise_operators_refuse_reals_with_a_fraction() -> None:
    error = error_of("y ^ 5.1", {"y": 5})
    assert (error.column, error.reason) == (3, "operator '^' needs integers, but 5.1 is not one")


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("!true", False),
        ("!false", True),
        ("!!true", True),
        ("!2", False),
        ("!0.0", True),
        ("1 && 0.5", True),
        ("0 || 0", False),
    ],
)
def test_logical_operators_give_booleans(source: str, expected: bool) -> None:
    assert run(source) is expected


def test_logical_operators_evaluate_both_sides_like_bt_cpp() -> None:
    values: dict[str, Any] = {}
    assert run("false && (z := 1)", values) is False
    assert values == {"z": 1}
    assert error_of("true || missing").reason == "variable 'missing' not found"


@pytest.mark.parametrize(
    ("source", "reason"),
    [
        ("'a' + 1", "operator '+' can't be applied to a string and a number"),
        ("'3' + 1", "operator '+' can't be applied to a string and a number"),
        ("'a' - 'b'", "operator '-' can't be applied to a string and a string"),
        ("'a' && true", "operator '&&' can't be applied to a string and a boolean"),
        ("-'a'", "operator '-' can't be applied to a string"),
        ("!'a'", "operator '!' can't be applied to a string"),
        ("1 .. 2", "operator '..' joins strings, but both operands are numbers"),
    ],
)
def test_type_errors(source: str, reason: str) -> None:
    assert error_of(source).reason == reason


# ---------------------------------------------------------------------------------- strings


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("A + B + C", "hello world"),
        ("A .. B", "hello "),
        ("A .. ' ' .. C", "hello world"),
        ("'n=' .. 3", "n=3"),
        ("3 .. 'x'", "3x"),
        ("'x=' .. 2.5", "x=2.5"),
        ("'flag=' .. true", "flag=1"),
        ("'' .. ''", ""),
        ("65..'x'", "65x"),  # '65..' is the integer 65 then the '..' operator
        ("N1..N2", "6566"),
    ],
)
def test_string_joining(source: str, expected: str) -> None:
    values = {"A": "hello", "B": " ", "C": "world", "N1": "65", "N2": "66"}
    assert run(source, values) == expected


def test_string_values_keep_their_whitespace() -> None:
    values = {"A": "", "B": "", "C": ""}
    run("A= '   right'; B= ' center '; C= 'left    '  ", values)
    assert values == {"A": "   right", "B": " center ", "C": "left    "}


# ---------------------------------------------------------------------------------- comparison


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("x < y", True),
        ("y > x", True),
        ("y != x", True),
        ("y == x", False),
        ("x > y", False),
        ("x <= 3", True),
        ("x >= 4", False),
        ("y == 5", True),
        ("x == 3.0", True),
        ("A != -1", True),  # BT.CPP issue 832: '!=' then a unary minus
        ("A == -1", False),
        ("A > -1", True),
        ("A < -1", False),
        ("0.1 + 0.2 == 0.3", True),  # == allows float32 epsilon ...
        ("1.00000001 == 1", True),
        ("1.001 == 1", False),
        ("0.1 + 0.2 <= 0.3", False),  # ... ordering does not
        ("0.1 + 0.2 != 0.3", False),
    ],
)
def test_number_comparisons(source: str, expected: bool) -> None:
    assert run(source, {"x": 3, "y": 5, "A": 0}) is expected


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("1 < 2 < 3", True),
        ("3 > 2 > 1", True),
        ("1 < 2 > 3", False),
        ("5 == 5 == 5", True),  # a chain, not (5 == 5) == 5
        ("5 == 5 != 3", True),
        ("1 <= 2 <= 3", True),
        ("3 >= 2 >= 1", True),
        ("1 < 3 < 2", False),
    ],
)
def test_chained_comparisons(source: str, expected: bool) -> None:
    assert run(source) is expected


def test_chained_comparison_stops_at_the_first_false_pair() -> None:
    assert run("1 > 2 > missing") is False


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("'hello' == 'hello'", True),
        ("'hello' != 'world'", True),
        ("'hello' < 'world'", True),
        ("'hello' > 'world'", False),
        ("'ab' < 'abc'", True),
        ("'B' < 'a'", True),  # byte order
    ],
)
def test_string_comparisons(source: str, expected: bool) -> None:
    assert run(source) is expected


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("par1 := '3'; par2 := 3; par1 == par2", True),  # a string meeting a number is read
        ("par1 := '3'; par2 := 4; par1 != par2", True),
        ("'3' < 4", True),
        ("4 <= '3.5'", False),
        ("'true' == 1", True),
        ("0 == 'false'", True),
        ("'RED' == 1", True),  # enum names too
        ("'BLUE' > RED", True),
    ],
)
def test_strings_compared_with_numbers_are_read_as_numbers(source: str, expected: bool) -> None:
    assert run(source, enums=COLORS) is expected


@pytest.mark.parametrize(
    ("source", "values", "reason"),
    [
        ("'abc' == 1", {}, "the string 'abc' is not a number, true/false or an enum name"),
        ("'3abc' == 3", {}, "the string '3abc' is not a number, true/false or an enum name"),
        ("p == 1", {"p": [1]}, "can't compare a 'list' object with a number"),
        ("p == p", {"p": object()}, "can't compare a 'object' object with a 'object' object"),
    ],
)
def test_comparison_errors(source: str, values: dict[str, Any], reason: str) -> None:
    assert error_of(source, values).reason == reason


# ---------------------------------------------------------------------------------- ternary


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("true ? 1 : 2", 1),
        ("false ? 1 : 2", 2),
        ("true ? 2 + 3 : 10", 5),
        ("false ? 10 : 2 + 3", 5),
        ("3 > 2 ? 'yes' : 'no'", "yes"),
        ("3 < 2 ? 'yes' : 'no'", "no"),
        ("y == x ? 'T' : 'F'", "F"),
        ("y != x ? 'T' : 'F'", "T"),
        ("false ? 1 : true ? 2 : 3", 2),  # right-associative
        ("2 ? 'a' : 'b'", "a"),  # a number is true when non-zero
        ("0.0 ? 'a' : 'b'", "b"),
        ("'1' ? 'a' : 'b'", "a"),  # BT.CPP reads a string condition as a number
        ("'0' ? 'a' : 'b'", "b"),
        ("true ? 1 : missing", 1),  # only the chosen branch runs
        ("v := 3 > 2 ? 10 : 20; v", 10),
        ("true ? (r := 'yes') : (r := 'no'); r", "yes"),
    ],
)
def test_ternary(source: str, expected: Any) -> None:
    assert run(source, {"x": 3, "y": 5}) == expected


@pytest.mark.parametrize("condition", ["'abc'", "''", "'true'"])
def test_ternary_refuses_a_string_condition_that_is_not_a_number(condition: str) -> None:
    error = error_of(f"{condition} ? 1 : 2")
    assert "is not a number" in error.reason
    assert error.column == len(condition) + 2


# ---------------------------------------------------------------------------------- assignment


def test_assignments_and_compound_operators_in_sequence() -> None:
    values: dict[str, Any] = {}
    variables = DictVariables(values)
    assert parse("x:= 3; y:=5; x+y").run(variables) == 8
    assert values == {"x": 3, "y": 5}
    for source, expected in [
        ("x+=1", 4),
        ("x += 1", 5),
        ("x-=1", 4),
        ("x -= 1", 3),
        ("x*=2", 6),
        ("-x", -6),
        ("x/=2", 3),
        ("y", 5),
        ("y/2", 2.5),
        ("y*2", 10),
        ("y-x", 2),
    ]:
        assert parse(source).run(variables) == expected, source
    assert values == {"x": 3, "y": 5}
    assert type(values["x"]) is int  # x /= 2 kept the integer entry an integer


@pytest.mark.parametrize(
    ("source", "start", "expected"),
    [
        ("x := 2", {}, 2),
        ("x := 2", {"x": 1}, 2),  # ':=' on an existing entry assigns like '='
        ("x = 2", {"x": 1}, 2),
        ("x = 2", {"x": None}, 2),  # an entry without a value takes anything
        ("x = 'a'", {"x": None}, "a"),
        ("x = 4.0", {"x": 1}, 4),  # an integer entry stays an integer
        ("x = '7'", {"x": 1}, 7),  # a string spelling a number goes into a number entry
        ("x = 'RED'", {"x": 1}, 3),
        ("x = 2", {"x": 1.5}, 2.0),
        ("x = true", {"x": 0}, 1),
        ("x = 1", {"x": False}, True),
        ("x = 'false'", {"x": True}, False),
        ("x = 'b'", {"x": "a"}, "b"),
        ("x += 'cd'", {"x": "ab"}, "abcd"),
        ("x += 0.5", {"x": 1.0}, 1.5),
        ("x *= 3", {"x": 1.5}, 4.5),
        ("x /= 2", {"x": 5.0}, 2.5),
        ("x -= 1", {"x": Fraction(5, 2)}, 1.5),  # other numbers are read as int or float
    ],
)
def test_assignment_keeps_the_kind_of_an_entry(
    source: str, start: dict[str, Any], expected: Any
) -> None:
    values = dict(start)
    assert run(source, values, {"RED": 3}) == expected
    assert values["x"] == expected
    assert type(values["x"]) is type(expected)


@pytest.mark.parametrize(
    ("source", "start", "reason"),
    [
        ("x = A", {"x": 3, "A": "hello"}, "the string 'hello' is not a number"),
        ("x = 'msg'", {"x": 3}, "the string 'msg' is not a number"),
        ("A = 1.0", {"A": "hello"}, "can't assign a number to the entry 'A', which holds a string"),
        ("x = 2.5", {"x": 3}, "the integer entry 'x' can't take 2.5 without losing its fraction"),
        ("x /= 2", {"x": 5}, "the integer entry 'x' can't take 2.5 without losing its fraction"),
        ("x = 2", {"x": True}, "the boolean entry 'x' can only take 0 or 1, not 2"),
        ("x += 1", {"x": "ab"}, "operator '+=' needs a number in 'x', which holds a string"),
        ("x -= 'a'", {"x": "ab"}, "operator '-=' can't be used with a string"),
        ("x += 'a'", {"x": 3}, "can't append a string to the entry 'x', which holds a number"),
        ("x += 1", {"x": None}, "the left operand of '+=' is not initialized"),
        ("x = y", {"x": 1, "y": None}, "the right operand of '=' is not initialized"),
        ("x = p", {"x": 1, "p": [1]}, "can't assign a 'list' object to the entry 'x'"),
    ],
)
def test_assignment_errors(source: str, start: dict[str, Any], reason: str) -> None:
    values = dict(start)
    assert error_of(source, values).reason.startswith(reason)
    assert values == start  # nothing was written


@pytest.mark.parametrize("source", ["new_var = 69", "new_var += 1", "new_var /= 2"])
def test_only_colon_equals_creates_an_entry(source: str) -> None:
    values: dict[str, Any] = {"x": 1}
    error = error_of(source, values)
    assert error.reason == "the blackboard entry 'new_var' doesn't exist yet; use ':=' to create it"
    assert error.column == 9
    assert values == {"x": 1}


def test_assignment_to_a_missing_entry_fails_before_running_its_right_side() -> None:
    values: dict[str, Any] = {}
    error_of("y = (z := 1)", values)
    assert values == {}


def test_boolean_entries() -> None:
    values: dict[str, Any] = {}
    run("v1:= true; v2:= false", values)
    assert values == {"v1": True, "v2": False}
    assert run(" v2 = true ", values) is True
    assert run(" v2 = !false ", values) is True
    assert run(" v2 = !v2 ", values) is False
    assert run("v1 && v2", values) is False
    assert run("v1 || v2", values) is True


def test_assignment_is_an_expression_and_chains() -> None:
    values: dict[str, Any] = {}
    assert run("a := b := 4", values) == 4
    assert values == {"a": 4, "b": 4}
    assert run("(c := 2) + 1", values) == 3


def test_objects_can_be_copied_between_entries_of_the_same_type() -> None:
    pose, other = object(), object()
    values = {"p1": pose, "p2": other}
    run("p3 := p1; p2 = p1", values)
    assert values["p2"] is pose and values["p3"] is pose
    assert error_of("p1 + 1", values).reason == (
        "operator '+' can't be applied to a 'object' object and a number"
    )


@pytest.mark.parametrize(
    ("source", "column"),
    [(" 'hello' = 'world' ", 10), (" 'hello' = 2.0 ", 10), (" 3.0 = 2.0 ", 6), ("x + 1 = 2", 7)]
    + [("-x := 1", 4), ("true += 1", 6)],
)
def test_assigning_to_anything_but_a_name_is_a_parse_error(source: str, column: int) -> None:
    with pytest.raises(ScriptError) as caught:
        parse(source)
    assert "must be the name of a blackboard entry" in caught.value.reason
    assert caught.value.column == column


def test_root_blackboard_names_pass_through_with_their_at_sign() -> None:
    values: dict[str, Any] = {}
    assert run("@x := 1; @x + 1", values) == 2
    assert values == {"@x": 1}


@pytest.mark.parametrize(
    ("source", "reason"),
    [
        ("x < 0", "the left operand of '<' is not initialized"),
        ("0 == x", "the right operand of '==' is not initialized"),
        ("x > 0", "the left operand of '>' is not initialized"),
        ("x + 1", "the left operand of '+' is not initialized"),
        ("x += 1", "the left operand of '+=' is not initialized"),
        ("-x", "the operand of '-' is not initialized"),
        ("x ? 1 : 2", "the condition of '?' has no value"),
    ],
)
def test_entries_without_a_value_cannot_be_computed_with(source: str, reason: str) -> None:
    assert error_of(source, {"x": None}).reason == reason


# ---------------------------------------------------------------------------------- enums


def test_enums() -> None:
    values: dict[str, Any] = {}
    for source in ("A:=RED", "B:=RED", "C:=BLUE"):
        run(source, values, COLORS)
    assert values == {"A": 1, "B": 1, "C": 3}
    assert run("A==B", values, COLORS) is True
    assert run("A!=C", values, COLORS) is True
    assert run("C == BLUE", values, COLORS) is True


def test_an_enum_wins_over_an_entry_of_the_same_name() -> None:
    values = {"RED": 99}
    assert run("RED", values, COLORS) == 1
    assert run("RED := 7; RED", values, COLORS) == 1  # assignment writes the entry ...
    assert values == {"RED": 7}  # ... which reading cannot see while the enum exists
    assert run("RED", values) == 7


def test_bt_cpp_tutorial_9_precondition() -> None:
    values: dict[str, Any] = {}
    enums = {"RED": 1, "BLUE": 2, "GREEN": 3, "THE_ANSWER": 42}
    run(" msg:='hello world' ", values, enums)
    run(" A:=THE_ANSWER; B:=3.14; color:=RED ", values, enums)
    assert values == {"msg": "hello world", "A": 42, "B": 3.14, "color": 1}
    assert run("A>-B && color != BLUE", values, enums) is True


# ---------------------------------------------------------------------------------- statements


def test_statements_run_in_order_and_the_last_one_is_the_value() -> None:
    values: dict[str, Any] = {}
    assert run("a:=1;;; b:=2;;", values) == 2
    assert values == {"a": 1, "b": 2}
    assert run("a:=10; b:=20; a+b", values) == 30
    assert run("A:=5;\nB:=6", values) == 6


@pytest.mark.parametrize("source", ["", "   ", "\t\n\r"])
def test_an_empty_script_is_an_error(source: str) -> None:
    with pytest.raises(ScriptError) as caught:
        parse(source)
    assert (caught.value.reason, caught.value.column) == ("empty script", None)


@pytest.mark.parametrize(
    ("source", "column", "reason"),
    [
        ("1 +", 4, "expected an expression after '+' but the script ends"),
        ("x := 3 * )", 10, "expected an expression after '*' but found ')'"),
        ("x := ", 6, "expected an expression after ':=' but the script ends"),
        (";x", 1, "expected an expression but found ';'"),
        ("a := 1; ; )", 11, "expected an expression but found ')'"),
        ("(1 + 2", 7, "expected ')' to close the '(' at column 1 but found the end of the script"),
        ("(1 + 2;", 7, "expected ')' to close the '(' at column 1 but found ';'"),
        ("true ? 1", 9, "expected ':' to complete the '?' at column 6 but found the end of the"),
        ("1 # 2", 3, "unexpected character '#'"),
        ("a . b", 3, "unexpected character '.' (strings are joined with '..')"),
        ("1 + x )", 7, "expected an operator, ';' or the end of the script but found ')'"),
        ("a:=1 b:=2", 6, "expected an operator, ';' or the end of the script but found 'b'"),
        ("1 'a'", 3, "expected an operator, ';' or the end of the script but found the string"),
        ("x and y", 3, "but found 'and' (the logical operators are written '&&', '||' and '!')"),
        ("not x", 5, "but found 'x' (the logical operators are written '&&', '||' and '!')"),
        ("x := 1e999", 6, "number '1e999' is too large"),
    ],
)
def test_parse_errors_name_what_was_expected_and_the_column(
    source: str, column: int, reason: str
) -> None:
    with pytest.raises(ScriptError) as caught:
        parse(source)
    assert caught.value.column == column
    assert reason in caught.value.reason
    assert str(caught.value) == f"{caught.value.reason} at column {column}"


def test_the_example_message_of_the_brief() -> None:
    with pytest.raises(ScriptError, match=r"^expected an expression after '\+' .* at column 7$"):
        parse("x:= 1+")


# ---------------------------------------------------------------------------------- limits


def test_nesting_is_bounded_before_python_recursion() -> None:
    assert run("(" * (MAX_NESTING - 1) + "1" + ")" * (MAX_NESTING - 1)) == 1
    for source in [
        "(" * MAX_NESTING + "1" + ")" * MAX_NESTING,
        "(" * 3000 + "1" + ")" * 3000,
        "!" * 500 + "true",
        "-" * 5000 + "1",
    ]:
        with pytest.raises(ScriptError, match="nested too deeply"):
            parse(source)


def test_deep_trees_built_without_parentheses_are_bounded_too() -> None:
    source = "1"
    for _ in range(20):  # each round wraps the tree in seven operators of falling precedence
        source = f"({source})*1+1&1|1==1&&1||1"
    with pytest.raises(ScriptError, match="nested too deeply"):
        parse(source)


def test_long_flat_expressions_are_fine() -> None:
    assert run("+".join(["1"] * 3000)) == 3000
    assert run(" && ".join(["true"] * 1000)) is True


def test_script_length_is_bounded() -> None:
    source = "1" + "+1" * ((MAX_SOURCE_LENGTH - 1) // 2)
    assert len(source) <= MAX_SOURCE_LENGTH and run(source) == (MAX_SOURCE_LENGTH + 1) // 2
    with pytest.raises(ScriptError, match="too long") as caught:
        parse(source + "+1")
    assert caught.value.column is None


# ---------------------------------------------------------------------------------- truthy


@pytest.mark.parametrize(
    ("value", "expected"),
    [(True, True), (False, False), (1, True), (0, False), (2, True), (-1, True)]
    + [(0.0, False), (0.5, True), (math.nan, True), (Fraction(0), False)],
)
def test_truthy_numbers(value: Any, expected: bool) -> None:
    assert truthy(value) is expected


@pytest.mark.parametrize("value", ["true", "", "abc", None, [], object()])
def test_truthy_refuses_strings_and_non_numbers(value: Any) -> None:
    with pytest.raises(ScriptError, match="neither true nor false"):
        truthy(value)


def test_truthy_of_script_results() -> None:
    values = {"find_enemy": 0}
    assert truthy(run("find_enemy==0", values)) is True  # BT.CPP issue 595 (_skipIf)
    assert truthy(run("!find_enemy", values)) is True
    assert truthy(run("find_enemy", values)) is False


# ---------------------------------------------------------------------------------- interface


def test_script_is_a_frozen_dataclass_compared_by_source() -> None:
    script = parse("x := 1")
    assert isinstance(script, Script) and script.source == "x := 1"
    assert script == Script("x := 1") and hash(script) == hash(Script("x := 1"))
    assert script != Script("x := 2")
    with pytest.raises(dataclasses.FrozenInstanceError):
        script.source = "y := 1"  # type: ignore[misc]
    with pytest.raises(ScriptError):
        Script("1 +")


def test_a_script_runs_again_against_other_variables() -> None:
    script = parse("n := n + 1")
    first, second = {"n": 1}, {"n": 10}
    script.run(DictVariables(first))
    script.run(DictVariables(first))
    script.run(DictVariables(second))
    assert (first, second) == ({"n": 3}, {"n": 11})


def test_script_error_is_a_value_error_and_pickles_with_its_column() -> None:
    error = ScriptError("bad thing", 4)
    assert isinstance(error, ValueError)
    assert (error.reason, error.column, str(error)) == ("bad thing", 4, "bad thing at column 4")
    copy = pickle.loads(pickle.dumps(error))
    assert (copy.reason, copy.column) == ("bad thing", 4)
    assert str(ScriptError("no column")) == "no column"


def test_dict_variables() -> None:
    backing: dict[str, Any] = {"a": 1}
    variables = DictVariables(backing)
    assert isinstance(variables, Variables)
    assert variables.values is backing
    assert variables.get("a") == 1 and variables.contains("a") and not variables.contains("b")
    with pytest.raises(KeyError):
        variables.get("b")
    variables.set("b", 2)
    assert backing == {"a": 1, "b": 2}
    assert DictVariables().values == {}


def test_scripting_is_a_pure_core_module() -> None:
    import vtm_bt.trees.scripting as scripting

    assert "py_trees" not in Path(scripting.__file__).read_text()
