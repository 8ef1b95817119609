"""The base of the frozen value types that cross process boundaries by the thousand (run records).

`dataclasses` pickles a slotted dataclass through a ``__getstate__`` and a
``__setstate__`` that look its fields up again on every call; a campaign's
records (a few hundred values each) then spend as long being pickled to the
parent process as being written to disk. `Frozen` pickles a value as the call
that makes it, the class with its fields: half the time, and the value is
checked again (its ``__post_init__``) as it is loaded.
"""

from __future__ import annotations

import dataclasses
from typing import Any

__all__ = ["Frozen"]


class Frozen:
    """Mixin of a frozen, slotted dataclass whose fields are all positional ``__init__`` arguments."""

    __slots__ = ()

    def __reduce__(self) -> tuple[type, tuple[Any, ...]]:
        return type(self), tuple([getattr(self, name) for name in _arguments(self)])


_ARGUMENTS: dict[type, tuple[str, ...]] = {}  # per class, found once


def _arguments(value: Any) -> tuple[str, ...]:
    """Return the names of the ``__init__`` arguments of `value`'s class, in order; refused for a class
    `Frozen` cannot rebuild."""
    cls = type(value)
    if cls not in _ARGUMENTS:
        fields = dataclasses.fields(value)
        if any(f.kw_only or not f.init for f in fields):
            raise TypeError(f"{cls.__name__}: Frozen needs every field a positional __init__ argument")
        _ARGUMENTS[cls] = tuple(f.name for f in fields)
    return _ARGUMENTS[cls]
