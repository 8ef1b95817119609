"""The one style of value checking: a refusal names the owner, the field and its unit.

Every frozen value type of rlsdrive checks its fields in ``__post_init__``
with these helpers, so a bad value is refused where it is made, with a
message such as ``ExperimentConfig.lam must be in (0, 1], got 1.5``; every
input file (path, bench file, record, calibration) is vetted by
`file_problem` before it is opened.
"""

from __future__ import annotations

import math
from pathlib import Path

__all__ = ["MAX_SEED", "file_problem", "finite", "in_range", "non_negative", "positive"]

MAX_SEED = 2**63 - 1
"""Seeds are whole numbers in [0, 2^63 - 1] (numpy's SeedSequence takes any, the records keep them)."""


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


def file_problem(path: Path, max_bytes: int | None = None) -> str | None:
    """What keeps an existing `path` from being read as an input file, or None.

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
