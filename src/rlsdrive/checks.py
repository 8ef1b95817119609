"""The one style of value checking: a refusal names the owner, the field and its unit.

Every frozen value type of rlsdrive checks its fields in ``__post_init__``
with these helpers, so a bad value is refused where it is made, with a
message such as ``ExperimentConfig.lam must be in (0, 1], got 1.5``.
"""

from __future__ import annotations

import math

__all__ = ["finite", "in_range", "non_negative", "positive"]


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def finite(owner: str, name: str, value: float, unit: str = "") -> None:
    """Refuse NaN and infinities."""
    if not math.isfinite(value):
        raise ValueError(f"{owner}.{name} must be finite, got {value!r}{_unit(unit)}")


def positive(owner: str, name: str, value: float, unit: str = "") -> None:
    """Refuse values that are not finite and > 0."""
    finite(owner, name, value, unit)
    if value <= 0.0:
        raise ValueError(f"{owner}.{name} must be > 0, got {value!r}{_unit(unit)}")


def non_negative(owner: str, name: str, value: float, unit: str = "") -> None:
    """Refuse values that are not finite and >= 0."""
    finite(owner, name, value, unit)
    if value < 0.0:
        raise ValueError(f"{owner}.{name} must be >= 0, got {value!r}{_unit(unit)}")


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
    if not (math.isfinite(value) and above and below):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise ValueError(f"{owner}.{name} must be in {interval}, got {value!r}{_unit(unit)}")
