"""A package's re-exported names, each imported on first use (PEP 562), so importing it loads nothing.

The names are those its ``if TYPE_CHECKING:`` block imports: one list, read by the
type checker as ordinary imports and here, from the package's source, as what to
load when a name is first asked for. ``import rlsdrive`` then costs what the names
a program uses cost, and a record can be loaded without the simulator's compiler.
"""

from __future__ import annotations

import ast
import importlib
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["exports"]


def _typing_imports(source: str) -> dict[str, str]:
    """Return {name: module} of the ``from module import name`` lines under ``if TYPE_CHECKING:``."""
    names: dict[str, str] = {}
    for node in ast.parse(source).body:
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            for statement in node.body:
                if isinstance(statement, ast.ImportFrom) and statement.module:
                    for alias in statement.names:
                        names[alias.asname or alias.name] = statement.module
    return names


def exports(package: str, file: str) -> tuple[list[str], Callable[[str], Any], Callable[[], list[str]]]:
    """Return the package's ``__all__``, ``__getattr__`` and ``__dir__``.

    Parameters
    ----------
    package, file : str
        The package's ``__name__`` and ``__file__``.

    Examples
    --------
    In a package's ``__init__.py``::

        from typing import TYPE_CHECKING
        from rlsdrive.lazy import exports

        if TYPE_CHECKING:
            from rlsdrive.sim.robot import SimulatedRobot

        __all__, __getattr__, __dir__ = exports(__name__, __file__)
    """
    where = _typing_imports(Path(file).read_text(encoding="utf-8"))

    def attribute(name: str) -> Any:
        module = where.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        setattr(sys.modules[package], name, value)  # the next access is a plain attribute
        return value

    def listing() -> list[str]:
        return sorted({*vars(sys.modules[package]), *where})

    return sorted(where), attribute, listing
