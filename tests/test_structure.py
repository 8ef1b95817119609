"""Files with one role stay small: no module of src/ over 400 lines, no function over 80 (issue 27).

Counted from the syntax tree, a function's docstring aside (its lines are documentation, not logic).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src" / "rlsdrive"
MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 80


def function_lengths(source: str) -> dict[str, int]:
    """Return each function's length in lines, its docstring left out, by ``name:line``."""
    out = {}
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            length = (node.end_lineno or node.lineno) - node.lineno + 1
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(getattr(first.value, "value", None), str):
                length -= (first.end_lineno or first.lineno) - first.lineno + 1
            out[f"{node.name}:{node.lineno}"] = length
    return out


def _modules() -> list[Path]:
    return sorted(SRC.rglob("*.py"))


def test_no_module_is_over_400_lines() -> None:
    lengths = {p.relative_to(SRC).as_posix(): p.read_text().count("\n") for p in _modules()}
    long = {name: n for name, n in lengths.items() if n > MAX_FILE_LINES}
    assert long == {}


def test_no_function_is_over_80_lines_docstring_aside() -> None:
    long = {
        f"{p.relative_to(SRC).as_posix()}:{name}": n
        for p in _modules()
        for name, n in function_lengths(p.read_text()).items()
        if n > MAX_FUNCTION_LINES
    }
    assert long == {}


@pytest.mark.parametrize(("body", "expected"), [(80, 81), (81, 82)])
def test_the_count_leaves_the_docstring_out_and_counts_the_rest(body: int, expected: int) -> None:
    # a negative control: the counter sees a long function, and does not count its docstring
    source = "def f():\n" + '    """Doc.\n\n    More.\n    """\n' + "    x = 1\n" * body
    assert function_lengths(source) == {"f:1": expected}
