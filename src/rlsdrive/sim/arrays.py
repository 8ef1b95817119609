"""What the simulator's step reads its tables from: a list or tuple in Python, a numpy array compiled."""

from __future__ import annotations

from typing import Any, Protocol

__all__ = ["Floats", "Rows"]


class Floats(Protocol):
    """Floats indexed by position (a list, a tuple, a numpy vector)."""

    def __len__(self) -> int: ...

    def __getitem__(self, index: int, /) -> Any: ...


class Rows(Protocol):
    """Rows of floats indexed by position (a tuple of tuples, a numpy matrix)."""

    def __len__(self) -> int: ...

    def __getitem__(self, index: int, /) -> Any: ...
