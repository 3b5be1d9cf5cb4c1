"""BehaviorTree.CPP 4 scripting language, in pure Python.

BehaviorTree.CPP trees carry small scripts: the ``code`` of ``Script`` and
``ScriptCondition``, the ``if`` of ``Precondition``, and the ``_skipIf``, ``_successIf``,
``_failureIf``, ``_while``, ``_onSuccess``, ``_onFailure``, ``_onHalted`` and ``_post``
attributes.  This module parses and runs that language with BT.CPP's semantics (checked
against BT.CPP 4.10: ``src/script_tokenizer.cpp``, ``src/script_parser.cpp`` and
``scripting/operators.hpp``)::

    script = parse("count := 0; count += 1; count > 0 && mode != MANUAL")
    script.run(DictVariables({"mode": 2}), enums={"MANUAL": 1})   # -> True

**Statements** are separated by ``;`` (extra ``;`` are fine); the value of the last one is
the script's value.  **Values** are numbers (integers and reals), booleans, strings and
whatever other object a blackboard entry holds (such objects can be copied, not computed with).

**Literals**: ``42``, ``0x2A``, ``3.14``, ``2e-3``, ``true``, ``false``, and strings in
single quotes, ``'hello'`` (no escapes, no double quotes).  **Names** (letters, digits and
``_``, optionally starting with ``@``, BT.CPP's prefix for the root blackboard, passed through
unchanged) are enum values when the ``enums`` table has them - the enum wins over a blackboard
entry of the same name - and blackboard entries otherwise.

**Operators**, loosest binding first:

============================  =====================================================
``:=  =  +=  -=  *=  /=``     assignment to an entry (the right side is a whole expression)
``c ? a : b``                 ternary (only the chosen branch is evaluated)
``||``                        logical or (both sides are evaluated: no short-circuit)
``&&``                        logical and (both sides are evaluated: no short-circuit)
``==  !=  <  <=  >  >=``      comparison; chains, ``1 < x <= 3`` is ``1 < x && x <= 3``
``|  ^``                      bitwise or, xor (integral operands)
``&``                         bitwise and
``+  -  ..``                  add, subtract; ``+`` also joins two strings, ``..`` joins a
                              string with a string or a number (``'n=' .. 3`` is ``'n=3'``)
``*  /``                      multiply, divide (``/`` is real division: ``5 / 2`` is 2.5)
``-  !  ~``  (prefix)         negate, logical not, bitwise complement
============================  =====================================================

There are no ``and``/``or``/``not`` keywords.  Comparisons give booleans; ``==`` and ``!=``
between reals allow float32 epsilon (``0.1 + 0.2 == 0.3`` holds).  A string compared with a
number is read as a number (digits, ``true``/``false`` or an enum name); otherwise strings are
never converted (``'3' + 1`` is an error).  The condition of ``?`` must be a number (a string
is read as one); for conditions of tree nodes, see :func:`truthy`.

**Assignment**: ``x := v`` creates ``x`` if it does not exist; ``=`` and the compound forms
need ``x`` to exist.  An entry that holds a value keeps its kind: a number entry takes numbers
(and strings that read as numbers), an integer entry only integral values, a boolean entry
only 0/1, a string entry only strings.  An entry holding ``None`` takes anything.

Differences from BT.CPP, all deliberate: ``+ - *`` on two integers give integers (BT.CPP
computes in doubles), ``true``/``false`` are ``bool``, reals concatenate as Python prints them
(``'2.5'``, not ``'2.500000'``); statements must be separated by ``;`` (BT.CPP 4.10 also
accepts them side by side); assigning to something that is not a name is a parse error (BT.CPP
fails when running); ``1 .. 2`` is an error (BT.CPP yields an empty value); integer literals
beyond 64 bits are errors (BT.CPP reads them as 0); a string read as a number must be a number
as a whole (BT.CPP accepts a leading number, ``'3abc'``).
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

__all__ = [
    "MAX_NESTING",
    "MAX_SOURCE_LENGTH",
    "DictVariables",
    "Script",
    "ScriptError",
    "Variables",
    "parse",
    "truthy",
]

#: Longest script accepted, in characters.
MAX_SOURCE_LENGTH = 10_000
#: Deepest nesting accepted (parentheses, prefix operators, operands of operators).
MAX_NESTING = 100

_FLOAT32_EPSILON = 1.1920928955078125e-07  # BT.CPP's tolerance for == and != on reals
_INT64_MIN, _INT64_MAX = -(2**63), 2**63 - 1
_EXACT_FLOAT_INT = 2**53 - 1  # largest integer a double holds exactly (BT.CPP's check)


class ScriptError(ValueError):
    """A script that does not parse or cannot be evaluated. .column (1-based, or None) and .reason.

    The column counts characters from the start of the script (a newline counts as one).
    """

    def __init__(self, reason: str, column: int | None = None):
        self.reason = reason
        self.column = column
        super().__init__(reason if column is None else f"{reason} at column {column}")

    def __reduce__(self) -> tuple[type[ScriptError], tuple[str, int | None]]:
        return (type(self), (self.reason, self.column))


@runtime_checkable
class Variables(Protocol):
    """The blackboard a script reads and writes."""

    def get(self, name: str) -> Any:
        """The value of entry ``name``; ``None`` for an entry without a value yet.

        Raises KeyError if the entry does not exist.
        """
        ...

    def set(self, name: str, value: Any) -> None:
        """Write entry ``name``, creating it if needed."""
        ...

    def contains(self, name: str) -> bool:
        """Whether entry ``name`` exists."""
        ...


class DictVariables:
    """Variables backed by a plain dict, ``values``; the dict given is used, not copied."""

    def __init__(self, values: dict[str, Any] | None = None):
        self.values: dict[str, Any] = {} if values is None else values

    def get(self, name: str) -> Any:
        """The value of ``name``; KeyError if it is not in ``values``."""
        return self.values[name]

    def set(self, name: str, value: Any) -> None:
        """Store ``value`` under ``name``."""
        self.values[name] = value

    def contains(self, name: str) -> bool:
        """Whether ``name`` is in ``values``."""
        return name in self.values

    def __repr__(self) -> str:
        return f"DictVariables({self.values!r})"


# --------------------------------------------------------------------------------------------
# Values


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real)


def _normalise(value: Any) -> Any:
    """Numbers of other Python types (Fraction, numpy scalars, ...) as int, float or bool."""
    if value is None or type(value) in (bool, int, float, str):
        return value
    if isinstance(value, bool | str):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    return value


def _kind(value: Any) -> str:
    """A value's kind, for messages: 'a number', 'a string', ..."""
    if value is None:
        return "no value"
    if isinstance(value, bool):
        return "a boolean"
    if _is_number(value):
        return "a number"
    if isinstance(value, str):
        return "a string"
    return f"a '{type(value).__name__}' object"


def _text(value: Any) -> str:
    """A string or number as ``..`` joins it: booleans as 1/0, as BT.CPP prints them."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "1" if value else "0"
    return str(value)


_NUMBER_TEXT = re.compile(
    r"-?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|-?(?:inf(?:inity)?|nan)",
    re.IGNORECASE,
)
_INTEGER_TEXT = re.compile(r"-?[0-9]+")


def _number_from_text(text: str) -> int | float | None:
    """The number a whole string spells (an int for plain digits), or None."""
    if _INTEGER_TEXT.fullmatch(text):
        return int(text)
    if _NUMBER_TEXT.fullmatch(text):
        return float(text)
    return None


def truthy(value: Any) -> bool:
    """Whether a script's result counts as true (ScriptCondition, Precondition, _skipIf, ...).

    Booleans are themselves; a number is true when non-zero (NaN too, as in C).  BT.CPP casts
    the result to ``bool`` and has no conversion from a string, so *any* string - even
    ``'true'`` or ``''`` - is an error there; so it is here (ScriptError), as are ``None`` (no
    value) and other objects.  BT.CPP also refuses integer-typed results other than 0 and 1
    (while accepting any double); here every non-zero number is true.
    """
    if isinstance(value, bool):
        return value
    if _is_number(value):
        return value != 0
    if value is None:
        raise ScriptError("the script gave no value, so it is neither true nor false")
    if isinstance(value, str):
        raise ScriptError(
            f"the script gave the string {value!r}; a string is neither true nor false "
            "(BT.CPP refuses to convert a string to bool)"
        )
    raise ScriptError(f"the script gave {_kind(value)}, which is neither true nor false")


# --------------------------------------------------------------------------------------------
# Tokens


@dataclass(frozen=True, slots=True)
class _Token:
    kind: str  # "int", "real", "string", "bool", "name", "op", "end" or "error"
    text: str  # as written (strings with their quotes)
    pos: int  # 0-based offset in the source
    value: Any = None  # a literal's value, a name, or an error token's reason

    def describe(self) -> str:
        if self.kind == "end":
            return "the end of the script"
        if self.kind == "string":
            return f"the string {self.text}"
        return f"'{self.text}'"


_WHITESPACE = frozenset(" \t\n\r")
_DIGITS = frozenset("0123456789")
_HEX_DIGITS = frozenset("0123456789abcdefABCDEF")
_TWO_CHAR_OPS = frozenset({"..", "&&", "||", "==", "!=", "<=", ">=", ":=", "+=", "-=", "*=", "/="})
_ONE_CHAR_OPS = frozenset("+-*/&|^~!<>=?:();")


def _ident_start(char: str) -> bool:
    return char == "_" or char == "@" or (char.isascii() and char.isalpha())


def _ident_char(char: str) -> bool:
    return char == "_" or (char.isascii() and char.isalnum())


def _tokenize(source: str) -> list[_Token]:
    """Split the source into tokens; a malformed one becomes an "error" token with a reason."""
    tokens: list[_Token] = []
    size = len(source)
    i = 0
    while i < size:
        char = source[i]
        if char in _WHITESPACE:
            i += 1
        elif char == "'":
            end = source.find("'", i + 1)
            if end < 0:
                tokens.append(_Token("error", source[i:], i, "unterminated string (no closing ')"))
                break
            tokens.append(_Token("string", source[i : end + 1], i, source[i + 1 : end]))
            i = end + 1
        elif char in _DIGITS:
            token = _scan_number(source, i)
            tokens.append(token)
            i += len(token.text)
        elif _ident_start(char):
            end = i + 1
            while end < size and _ident_char(source[end]):
                end += 1
            word = source[i:end]
            if word in ("true", "false"):
                tokens.append(_Token("bool", word, i, word == "true"))
            else:
                tokens.append(_Token("name", word, i, word))
            i = end
        elif source[i : i + 2] in _TWO_CHAR_OPS:
            tokens.append(_Token("op", source[i : i + 2], i))
            i += 2
        elif char in _ONE_CHAR_OPS:
            tokens.append(_Token("op", char, i))
            i += 1
        else:
            if char == '"':
                reason = "unexpected character '\"' (strings are written in single quotes)"
            elif char == ".":
                reason = "unexpected character '.' (strings are joined with '..')"
            else:
                reason = f"unexpected character {char!r}"
            tokens.append(_Token("error", char, i, reason))
            i += 1
    tokens.append(_Token("end", "", size))
    return tokens


def _scan_number(source: str, start: int) -> _Token:
    """The number token at ``start`` (a digit): decimal or hex integer, or real."""
    size = len(source)

    def skip_garbage(i: int) -> int:
        while i < size and (_ident_char(source[i]) or source[i] == "."):
            i += 1
        return i

    def skip_digits(i: int, digits: frozenset[str] = _DIGITS) -> int:
        while i < size and source[i] in digits:
            i += 1
        return i

    bad = False
    real = False
    if source.startswith(("0x", "0X"), start):
        end = skip_digits(start + 2, _HEX_DIGITS)
        bad = end == start + 2
        if end < size and (source[end] == "." or _ident_char(source[end])):
            bad, end = True, skip_garbage(end)
    else:
        end = skip_digits(start)
        if end < size and source[end] == ".":
            if source.startswith("..", end):
                pass  # "65..x": the integer 65, then the '..' operator
            elif end + 1 < size and source[end + 1] in _DIGITS:
                real, end = True, skip_digits(end + 1)
            else:
                bad, end = True, skip_garbage(end + 1)  # "65." or "65.x"
        if not bad and end < size and source[end] in "eE":
            real, end = True, end + 1
            if end < size and source[end] in "+-":
                end += 1
            if end < size and source[end] in _DIGITS:
                end = skip_digits(end)
            else:
                bad, end = True, skip_garbage(end)
        if not bad and end < size and _ident_start(source[end]):
            bad, end = True, skip_garbage(end + 1)  # "3foo"
    text = source[start:end]
    if bad:
        return _Token("error", text, start, f"invalid number '{text}'")
    if real:
        value: int | float = float(text)
        if math.isinf(value):
            return _Token("error", text, start, f"number '{text}' is too large")
        return _Token("real", text, start, value)
    value = int(text, 16) if text[1:2] in ("x", "X") else int(text)
    if value > _INT64_MAX:
        return _Token("error", text, start, f"integer '{text}' does not fit in 64 bits")
    return _Token("int", text, start, value)


# --------------------------------------------------------------------------------------------
# Syntax tree (every node knows its depth, so evaluation can never recurse too deeply)


@dataclass(frozen=True, slots=True)
class _Literal:
    value: Any
    column: int
    depth: int = 1


@dataclass(frozen=True, slots=True)
class _Name:
    name: str
    column: int
    depth: int = 1


@dataclass(frozen=True, slots=True)
class _Unary:
    op: str
    operand: _Node
    column: int
    depth: int


@dataclass(frozen=True, slots=True)
class _Chain:
    """Left-associative operators of one precedence level: ``first op1 x1 op2 x2 ...``."""

    first: _Node
    rest: tuple[tuple[str, int, _Node], ...]  # (operator, column, operand)
    depth: int


@dataclass(frozen=True, slots=True)
class _Comparison:
    """``first op1 x1 op2 x2 ...``, true when every adjacent pair compares true."""

    first: _Node
    rest: tuple[tuple[str, int, _Node], ...]
    depth: int


@dataclass(frozen=True, slots=True)
class _Ternary:
    condition: _Node
    then: _Node
    otherwise: _Node
    column: int
    depth: int


@dataclass(frozen=True, slots=True)
class _Assignment:
    name: str
    op: str
    value: _Node
    column: int
    depth: int


_Node = _Literal | _Name | _Unary | _Chain | _Comparison | _Ternary | _Assignment

# Binding powers, as BT.CPP's Pratt parser defines them: higher binds tighter.
_ASSIGNMENT_POWER = 2
_TERNARY_POWER = 4
_COMPARISON_POWER = 10
_PREFIX_POWER = 20
_ASSIGNMENTS = frozenset({":=", "=", "+=", "-=", "*=", "/="})
_COMPARISONS = frozenset({"==", "!=", "<", "<=", ">", ">="})
_POWER = {
    **dict.fromkeys(_ASSIGNMENTS, _ASSIGNMENT_POWER),
    "?": _TERNARY_POWER,
    "||": 6,
    "&&": 8,
    **dict.fromkeys(_COMPARISONS, _COMPARISON_POWER),
    "|": 12,
    "^": 12,
    "&": 14,
    "+": 16,
    "-": 16,
    "..": 16,
    "*": 18,
    "/": 18,
}
_LOGICAL_WORDS = frozenset({"and", "or", "not"})


def _depth(*nodes: _Node) -> int:
    return 1 + max(node.depth for node in nodes)


class _Parser:
    """Recursive-descent (precedence-climbing) parser over the token list."""

    def __init__(self, source: str):
        self._tokens = _tokenize(source)
        self._index = 0
        self._nesting = 0

    def parse(self) -> tuple[_Node, ...]:
        if self._tokens[0].kind == "end":
            raise ScriptError("empty script")
        statements = [self._expression(0)]
        while not self._at_end():
            token = self._peek()
            if not self._is_op(token, ";"):
                raise self._separator_error(token)
            while self._is_op(self._peek(), ";"):
                self._advance()
            if not self._at_end():
                statements.append(self._expression(0))
        return tuple(statements)

    # token access ---------------------------------------------------------------------------

    def _peek(self) -> _Token:
        token = self._tokens[self._index]
        if token.kind == "error":
            raise ScriptError(token.value, token.pos + 1)
        return token

    def _advance(self) -> _Token:
        token = self._peek()
        if token.kind != "end":
            self._index += 1
        return token

    def _at_end(self) -> bool:
        return self._peek().kind == "end"

    @staticmethod
    def _is_op(token: _Token, text: str) -> bool:
        return token.kind == "op" and token.text == text

    def _previous(self) -> _Token | None:
        return self._tokens[self._index - 1] if self._index else None

    # grammar --------------------------------------------------------------------------------

    def _expression(self, min_power: int) -> _Node:
        self._nesting += 1
        try:
            if self._nesting > MAX_NESTING:
                raise ScriptError(
                    f"expression nested too deeply (more than {MAX_NESTING} levels)",
                    self._peek().pos + 1,
                )
            left = self._prefix()
            while True:
                token = self._peek()
                power = _POWER.get(token.text) if token.kind == "op" else None
                if power is None or power < min_power:
                    return left
                if token.text in _ASSIGNMENTS:
                    return self._assignment(left)
                if token.text == "?":
                    return self._ternary(left)
                if token.text in _COMPARISONS:
                    left = self._comparison(left)
                else:
                    left = self._chain(left, power)
        finally:
            self._nesting -= 1

    def _prefix(self) -> _Node:
        token = self._peek()
        if token.kind == "op" and token.text in ("-", "!", "~"):
            self._advance()
            operand = self._expression(_PREFIX_POWER)
            return self._checked(_Unary(token.text, operand, token.pos + 1, _depth(operand)))
        if self._is_op(token, "("):
            self._advance()
            inner = self._expression(0)
            closing = self._peek()
            if not self._is_op(closing, ")"):
                raise ScriptError(
                    f"expected ')' to close the '(' at column {token.pos + 1} "
                    f"but found {closing.describe()}",
                    closing.pos + 1,
                )
            self._advance()
            return inner
        if token.kind in ("int", "real", "string", "bool"):
            self._advance()
            return _Literal(token.value, token.pos + 1)
        if token.kind == "name":
            self._advance()
            return _Name(token.value, token.pos + 1)
        previous = self._previous()
        where = (
            "" if previous is None or self._is_op(previous, ";") else f" after '{previous.text}'"
        )
        found = "the script ends" if token.kind == "end" else f"found {token.describe()}"
        raise ScriptError(f"expected an expression{where} but {found}", token.pos + 1)

    def _chain(self, first: _Node, power: int) -> _Node:
        rest: list[tuple[str, int, _Node]] = []
        while (token := self._peek()).kind == "op" and _POWER.get(token.text) == power:
            self._advance()
            rest.append((token.text, token.pos + 1, self._expression(power + 1)))
        nodes = (first, *(operand for _, _, operand in rest))
        return self._checked(_Chain(first, tuple(rest), _depth(*nodes)), rest[0][1])

    def _comparison(self, first: _Node) -> _Node:
        rest: list[tuple[str, int, _Node]] = []
        while (token := self._peek()).kind == "op" and token.text in _COMPARISONS:
            self._advance()
            rest.append((token.text, token.pos + 1, self._expression(_COMPARISON_POWER + 1)))
        nodes = (first, *(operand for _, _, operand in rest))
        return self._checked(_Comparison(first, tuple(rest), _depth(*nodes)), rest[0][1])

    def _ternary(self, condition: _Node) -> _Node:
        mark = self._advance()
        then = self._expression(0)
        colon = self._peek()
        if not self._is_op(colon, ":"):
            raise ScriptError(
                f"expected ':' to complete the '?' at column {mark.pos + 1} "
                f"but found {colon.describe()}",
                colon.pos + 1,
            )
        self._advance()
        otherwise = self._expression(_TERNARY_POWER)
        node = _Ternary(
            condition, then, otherwise, mark.pos + 1, _depth(condition, then, otherwise)
        )
        return self._checked(node)

    def _assignment(self, target: _Node) -> _Node:
        token = self._advance()
        if not isinstance(target, _Name):
            raise ScriptError(
                f"the left side of '{token.text}' must be the name of a blackboard entry",
                token.pos + 1,
            )
        value = self._expression(0)
        return self._checked(
            _Assignment(target.name, token.text, value, token.pos + 1, _depth(value))
        )

    @staticmethod
    def _checked(node: _Node, column: int | None = None) -> _Node:
        if node.depth > MAX_NESTING:
            raise ScriptError(
                f"expression nested too deeply (more than {MAX_NESTING} levels)",
                node.column if column is None else column,
            )
        return node

    def _separator_error(self, token: _Token) -> ScriptError:
        reason = f"expected an operator, ';' or the end of the script but found {token.describe()}"
        previous = self._previous()
        if token.text in _LOGICAL_WORDS or (previous is not None and previous.text == "not"):
            reason += " (the logical operators are written '&&', '||' and '!')"
        return ScriptError(reason, token.pos + 1)


# --------------------------------------------------------------------------------------------
# Evaluation


class _Evaluator:
    """Runs syntax trees against one Variables and enum table."""

    __slots__ = ("_enums", "_variables")

    def __init__(self, variables: Variables, enums: Mapping[str, int] | None):
        self._variables = variables
        self._enums = enums

    def evaluate(self, node: _Node) -> Any:
        match node:
            case _Literal():
                return node.value
            case _Name():
                return self._load(node.name, node.column)
            case _Chain():
                value = self.evaluate(node.first)
                for op, column, operand in node.rest:
                    value = _binary(op, value, self.evaluate(operand), column)
                return value
            case _Comparison():
                return self._comparison(node)
            case _Unary():
                return _unary(node.op, self.evaluate(node.operand), node.column)
            case _Ternary():
                chosen = self._condition(self.evaluate(node.condition), node.column)
                return self.evaluate(node.then if chosen else node.otherwise)
            case _Assignment():
                return self._assign(node)
        raise AssertionError(f"unknown node {node!r}")  # pragma: no cover

    def _load(self, name: str, column: int) -> Any:
        if self._enums is not None and name in self._enums:
            return int(self._enums[name])
        try:
            value = self._variables.get(name)
        except KeyError:
            raise ScriptError(f"variable '{name}' not found", column) from None
        return _normalise(value)

    def _string_as_number(self, text: str, column: int) -> int | float:
        """A string read as a number, as BT.CPP does when a string meets a number."""
        if text == "true":
            return 1
        if text == "false":
            return 0
        if self._enums is not None and text in self._enums:
            return int(self._enums[text])
        number = _number_from_text(text)
        if number is None:
            raise ScriptError(
                f"the string {text!r} is not a number, true/false or an enum name", column
            )
        return number

    def _comparison(self, node: _Comparison) -> bool:
        left = self.evaluate(node.first)
        for op, column, operand in node.rest:
            right = self.evaluate(operand)
            _require_value(left, "left", op, column)
            _require_value(right, "right", op, column)
            if isinstance(left, str) and _is_number(right):
                left = self._string_as_number(left, column)
            elif _is_number(left) and isinstance(right, str):
                right = self._string_as_number(right, column)
            elif not (
                (_is_number(left) and _is_number(right))
                or (isinstance(left, str) and isinstance(right, str))
            ):
                raise ScriptError(f"can't compare {_kind(left)} with {_kind(right)}", column)
            if not _compare(op, left, right):
                return False
            left = right
        return True

    @staticmethod
    def _condition(value: Any, column: int) -> bool:
        """The ternary's test: a number is true when non-zero; a string must spell a number."""
        if value is None:
            raise ScriptError("the condition of '?' has no value", column)
        if _is_number(value):
            return value != 0
        if isinstance(value, str):
            number = _number_from_text(value)
            if number is None:
                raise ScriptError(
                    f"the condition of '?' is the string {value!r}, which is not a number",
                    column,
                )
            return number != 0
        raise ScriptError(f"the condition of '?' is {_kind(value)}, not a number", column)

    def _assign(self, node: _Assignment) -> Any:
        name, op, column = node.name, node.op, node.column
        exists = self._variables.contains(name)
        if not exists and op != ":=":
            raise ScriptError(
                f"the blackboard entry '{name}' doesn't exist yet; use ':=' to create it", column
            )
        value = self.evaluate(node.value)
        _require_value(value, "right", op, column)
        current = _normalise(self._variables.get(name)) if exists else None
        if op in (":=", "="):
            stored = value if current is None else self._convert(current, value, name, column)
        else:
            if current is None:
                raise ScriptError(f"the left operand of '{op}' is not initialized", column)
            stored = _compound(op, current, value, name, column)
        self._variables.set(name, stored)
        return stored

    def _convert(self, current: Any, value: Any, name: str, column: int) -> Any:
        """``value`` as it can be stored in an entry that now holds ``current``."""
        if isinstance(value, str) and isinstance(current, str):
            return value
        if isinstance(value, str) and _is_number(current):
            return _number_into(current, self._string_as_number(value, column), name, column)
        if _is_number(value) and _is_number(current):
            return _number_into(current, value, name, column)
        if not isinstance(value, str | numbers.Real) and type(value) is type(current):
            return value
        raise ScriptError(
            f"can't assign {_kind(value)} to the entry '{name}', which holds {_kind(current)}",
            column,
        )


def _require_value(value: Any, side: str, op: str, column: int) -> None:
    if value is None:
        raise ScriptError(f"the {side} operand of '{op}' is not initialized", column)


def _same(left: float, right: float) -> bool:
    """BT.CPP's == on numbers: exact for integers, within float32 epsilon for reals."""
    if isinstance(left, int) and isinstance(right, int):
        return left == right
    try:
        return left == right or abs(float(left) - float(right)) <= _FLOAT32_EPSILON
    except OverflowError:
        return False


def _compare(op: str, left: Any, right: Any) -> bool:
    if op == "==":
        return _same(left, right) if _is_number(left) else left == right
    if op == "!=":
        return not _same(left, right) if _is_number(left) else left != right
    if op == "<":
        return left < right
    if op == "<=":
        return left <= right
    if op == ">":
        return left > right
    return left >= right


def _divide(left: float, right: float, column: int) -> float:
    """Real division with IEEE results for a zero divisor, as doubles divide in C++."""
    try:
        numerator, denominator = float(left), float(right)
    except OverflowError:
        raise ScriptError("number too large for '/'", column) from None
    if denominator == 0.0:
        if numerator == 0.0 or math.isnan(numerator):
            return math.nan
        return math.copysign(math.inf, numerator) * math.copysign(1.0, denominator)
    try:
        return numerator / denominator
    except OverflowError:
        return math.copysign(math.inf, numerator) * math.copysign(1.0, denominator)


def _integer(value: Any, op: str, column: int) -> int:
    """An operand of a bitwise operator: an integer, or a real with no fraction."""
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float) and value.is_integer():
        return int(value)
    raise ScriptError(f"operator '{op}' needs integers, but {value!r} is not one", column)


def _binary(op: str, left: Any, right: Any, column: int) -> Any:
    _require_value(left, "left", op, column)
    _require_value(right, "right", op, column)
    if _is_number(left) and _is_number(right):
        try:
            if op == "+":
                return left + right
            if op == "-":
                return left - right
            if op == "*":
                return left * right
        except OverflowError:
            raise ScriptError(f"number too large for '{op}'", column) from None
        if op == "/":
            return _divide(left, right, column)
        if op == "&":
            return _integer(left, op, column) & _integer(right, op, column)
        if op == "|":
            return _integer(left, op, column) | _integer(right, op, column)
        if op == "^":
            return _integer(left, op, column) ^ _integer(right, op, column)
        if op == "&&":
            return bool(left) and bool(right)
        if op == "||":
            return bool(left) or bool(right)
        raise ScriptError("operator '..' joins strings, but both operands are numbers", column)
    if op == "+" and isinstance(left, str) and isinstance(right, str):
        return left + right
    joinable = str | numbers.Real
    if op == ".." and isinstance(left, joinable) and isinstance(right, joinable):
        return _text(left) + _text(right)
    raise ScriptError(
        f"operator '{op}' can't be applied to {_kind(left)} and {_kind(right)}", column
    )


def _unary(op: str, value: Any, column: int) -> Any:
    if value is None:
        raise ScriptError(f"the operand of '{op}' is not initialized", column)
    if not _is_number(value):
        raise ScriptError(f"operator '{op}' can't be applied to {_kind(value)}", column)
    if op == "-":
        return -value
    if op == "!":
        return not value
    # '~': BT.CPP truncates a real to a 64-bit integer first
    if isinstance(value, float):
        if not (math.isfinite(value) and _INT64_MIN <= value < 2.0**63):
            raise ScriptError(f"number {value!r} out of range for '~'", column)
        value = int(value)
    return ~int(value)


def _number_into(current: Any, value: Any, name: str, column: int) -> Any:
    """``value`` converted to the kind of number ``current`` is (bool, int or float)."""
    if isinstance(current, bool):
        if value in (0, 1):
            return bool(value)
        problem = f"the boolean entry '{name}' can only take 0 or 1, not {value!r}"
    elif isinstance(current, int):
        if isinstance(value, int):
            return int(value)
        if value.is_integer():
            return int(value)
        problem = f"the integer entry '{name}' can't take {value!r} without losing its fraction"
    else:
        if not isinstance(value, int) or isinstance(value, bool) or abs(value) <= _EXACT_FLOAT_INT:
            return float(value)
        problem = f"the real entry '{name}' can't hold {value} exactly"
    raise ScriptError(problem, column)


def _compound(op: str, current: Any, value: Any, name: str, column: int) -> Any:
    """The new value of entry ``name`` after ``name op value`` (``+=``, ``-=``, ...)."""
    if _is_number(value):
        if not _is_number(current):
            raise ScriptError(
                f"operator '{op}' needs a number in '{name}', which holds {_kind(current)}", column
            )
        return _number_into(current, _binary(op[0], current, value, column), name, column)
    if isinstance(value, str):
        if op != "+=":
            raise ScriptError(f"operator '{op}' can't be used with a string", column)
        if not isinstance(current, str):
            raise ScriptError(
                f"can't append a string to the entry '{name}', which holds {_kind(current)}", column
            )
        return current + value
    raise ScriptError(f"operator '{op}' can't be used with {_kind(value)}", column)


# --------------------------------------------------------------------------------------------
# Public API


@dataclass(frozen=True)
class Script:
    """A parsed script; constructing one parses ``source`` (ScriptError if it does not parse)."""

    source: str
    _statements: tuple[_Node, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.source, str):
            raise TypeError(f"a script's source must be a str, not {type(self.source).__name__}")
        if len(self.source) > MAX_SOURCE_LENGTH:
            raise ScriptError(
                f"script too long ({len(self.source)} characters; at most {MAX_SOURCE_LENGTH})"
            )
        object.__setattr__(self, "_statements", _Parser(self.source).parse())

    def run(self, variables: Variables, enums: Mapping[str, int] | None = None) -> Any:
        """Execute every statement (separated by ';') in order; return the value of the last one."""
        evaluator = _Evaluator(variables, enums)
        result = None
        for statement in self._statements:
            result = evaluator.evaluate(statement)
        return result


def parse(source: str) -> Script:
    """Parse ``source``; ScriptError, with the column of the problem, if it is not a script."""
    return Script(source)
