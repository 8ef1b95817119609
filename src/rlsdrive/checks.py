"""The one style of value checking: a refusal names the owner, the field and its unit.

Every frozen value type of rlsdrive checks its fields in ``__post_init__``
with these helpers, so a bad value is refused where it is made, with a
message such as ``ExperimentConfig.lam must be in (0, 1], got 1.5``; every
input file (path, bench file, record, calibration) is vetted by
`file_problem` before it is opened, and its numbers by `real` and `whole`: a
bool is no number, and an integer too large for a float (400 digits) or too
long for Python to read (5000) is refused by name, never an `OverflowError`.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import re
import sys
import tomllib
from pathlib import Path
from typing import Any

__all__ = [
    "MAX_SEED",
    "LongInteger",
    "file_problem",
    "finite",
    "in_float_range",
    "in_range",
    "json_integer",
    "non_negative",
    "number_fields",
    "positive",
    "real",
    "reals",
    "shown",
    "toml_document",
    "whole",
]

MAX_SEED = 2**63 - 1
"""Seeds are whole numbers in [0, 2^63 - 1] (numpy's SeedSequence takes any, the records keep them)."""


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


class LongInteger:
    """Stands in for an integer of a file too long for Python to read (`json_integer`): no number
    to any check, and named by its length."""

    __slots__ = ("digits",)

    def __init__(self, digits: int) -> None:
        self.digits = digits

    def __repr__(self) -> str:
        return f"an integer of {self.digits} digits"


def json_integer(text: str) -> int | LongInteger:
    """Read an integer of a JSON file (``json.loads(..., parse_int=json_integer)``): a `LongInteger` past
    the digits Python reads (`sys.get_int_max_str_digits`), so that the field's check names it."""
    digits = len(text.lstrip("-"))
    limit = sys.get_int_max_str_digits()
    return LongInteger(digits) if limit and digits > limit else int(text)


def shown(value: object) -> str:
    """`value` as a message shows it: its repr, at most 60 characters; an integer of more than 30
    digits by its length."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**30:
        try:
            return f"an integer of {len(str(abs(value)))} digits"
        except ValueError:  # past the digits Python prints
            return f"an integer of more than {sys.get_int_max_str_digits()} digits"
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:57]}..."


def in_float_range(value: int) -> bool:
    """Whether the int `value` converts to a float (at most about 1.8e308)."""
    try:
        float(value)
    except OverflowError:
        return False
    return True


def _is_finite(value: float) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an int beyond the floats
        return False


def _not_finite(owner: str, name: str, value: object, unit: str) -> str:
    if isinstance(value, int):  # not a float: an int beyond the floats
        return f"{owner}.{name} is too large: {shown(value)}{f' (in {unit})' if unit else ''}"
    return f"{owner}.{name} must be finite, got {shown(value)}{_unit(unit)}"


def real(owner: str, name: str, value: object, unit: str = "") -> float:
    """`value` as a finite float: any real number (int, float, numpy's floats and integers), not a
    bool; anything else raises `ValueError` naming the field."""
    if type(value) is float:  # the common case, first
        if math.isfinite(value):
            return value
    elif isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(
            f"{owner}.{name} must be a number{f' in {unit}' if unit else ''}, got {shown(value)}"
        )
    else:
        try:
            number = float(value)
        except OverflowError:  # an int beyond the floats
            number = math.inf
        if math.isfinite(number):
            return number
    raise ValueError(_not_finite(owner, name, value, unit))


def reals(value: object, owner: str, *fields: tuple[str, str]) -> None:
    """Check each (field, unit) of the frozen dataclass `value` with `real` and keep it as a float."""
    for name, unit in fields:
        given = getattr(value, name)
        number = real(owner, name, given, unit)
        if number is not given:
            object.__setattr__(value, name, number)


def whole(owner: str, name: str, value: object, low: int, high: int) -> int:
    """`value` as an int in [low, high]: an integer (numpy's too), not a bool nor a float."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{owner}.{name} must be a whole number, got {shown(value)}")
    number = int(value)
    if not low <= number <= high:
        raise ValueError(f"{owner}.{name} must be in [{low}, {high}], got {shown(value)}")
    return number


def finite(owner: str, name: str, value: float, unit: str = "") -> None:
    """Refuse NaN and infinities (and an int beyond the floats)."""
    if not _is_finite(value):
        raise ValueError(_not_finite(owner, name, value, unit))


def positive(owner: str, name: str, value: float, unit: str = "") -> None:
    """Refuse values that are not finite and > 0."""
    finite(owner, name, value, unit)
    if value <= 0.0:
        raise ValueError(f"{owner}.{name} must be > 0, got {shown(value)}{_unit(unit)}")


def non_negative(owner: str, name: str, value: float, unit: str = "") -> None:
    """Refuse values that are not finite and >= 0."""
    finite(owner, name, value, unit)
    if value < 0.0:
        raise ValueError(f"{owner}.{name} must be >= 0, got {shown(value)}{_unit(unit)}")


def number_fields(owner: object, strict: tuple[str, ...] = ()) -> None:
    """Refuse a dataclass `owner` whose number fields are not all finite, or whose `strict` ones
    are not all > 0 (a bool is no number here)."""
    name = type(owner).__name__
    for f in dataclasses.fields(owner):  # type: ignore[arg-type]
        value = getattr(owner, f.name)
        if isinstance(value, float | int) and not isinstance(value, bool):
            (positive if f.name in strict else finite)(name, f.name, value)


def in_range(
    owner: str,
    name: str,
    value: float,
    low: float,
    high: float,
    unit: str = "",
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> None:
    """Refuse values outside [low, high]; an open end excludes its bound."""
    above = value > low if low_open else value >= low
    below = value < high if high_open else value <= high
    if not (_is_finite(value) and above and below):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise ValueError(f"{owner}.{name} must be in {interval}, got {shown(value)}{_unit(unit)}")


def file_problem(path: Path, max_bytes: int | None = None) -> str | None:
    """Return what keeps an existing `path` from being read as an input file, or None.

    Not a regular file (a folder; a named pipe, whose read would block), or
    larger than `max_bytes`. A path that does not exist is None too: the
    caller's own read says so in its words.
    """
    if not path.exists():
        return None
    if not path.is_file():
        return "not a regular file"
    if max_bytes is not None and path.stat().st_size > max_bytes:
        return f"larger than {max_bytes} bytes"
    return None


def toml_document(text: str) -> dict[str, Any]:
    """Parse the TOML document `text`; any fault is a one-line `ValueError` (``invalid TOML: ...``).

    tomllib's own syntax errors, and what it lets through: an integer too long
    for Python to read (its line and key named) and nesting too deep for its
    recursion.
    """
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"invalid TOML: {error}") from None
    except RecursionError:
        raise ValueError("invalid TOML: nested too deeply") from None
    except ValueError as error:  # int(): more digits than sys.get_int_max_str_digits()
        limit = sys.get_int_max_str_digits()
        match = re.search(rf"[0-9][0-9_]{{{limit},}}", text)
        if match is None:
            raise ValueError(f"invalid TOML: {error}") from None
        line = text.count("\n", 0, match.start()) + 1
        start = text.rfind("\n", 0, match.start()) + 1
        key = re.match(r"\s*([A-Za-z0-9_.\"'-]+)\s*=", text[start : match.start()])
        where = f"line {line}" + (f", key {key.group(1)}" if key else "")
        digits = sum(c.isdigit() for c in match.group())
        raise ValueError(f"invalid TOML: {where}: an integer of {digits} digits (at most {limit})") from None
