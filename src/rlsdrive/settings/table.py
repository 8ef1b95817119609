"""Write docs/settings.md's table from the declarations: ``python -m rlsdrive.settings.table``."""

from __future__ import annotations

import enum
import sys
from collections.abc import Iterator

from rlsdrive.settings.declare import Declared, declared
from rlsdrive.settings.experiment import ExperimentConfig

__all__ = ["markdown"]

_HEAD = """# Settings

Every setting of a run, by component, as `ExperimentConfig` holds them and
the command line takes them (`run`, `compare`, `bench`, `dashboard`).
Generated from the declarations in `src/rlsdrive/settings/`:
`python -m rlsdrive.settings.table > docs/settings.md` (a test checks it is current).
"""


def _range(item: Declared) -> str:
    spec = item.setting
    if isinstance(item.default, enum.Enum):
        return ", ".join(str(m.value) for m in type(item.default))
    if spec.choices:
        return ", ".join(spec.choices)
    if isinstance(item.default, bool):
        return "flag"
    if spec.positive:
        return "> 0"
    if spec.low is None and spec.high is None:
        return "any"
    low = "-inf" if spec.low is None else f"{spec.low:g}"
    high = "inf" if spec.high is None else f"{spec.high:g}"
    return f"{'(' if spec.low_open else '['}{low}, {high}{')' if spec.high_open else ']'}"


def _default(value: object) -> str:
    if isinstance(value, enum.Enum):
        return str(value.value)
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value).lower() if isinstance(value, bool) else str(value)


def _rows(cls: type, table: str | None) -> Iterator[str]:
    for item in declared(cls):
        if item.is_nested:
            continue
        text = item.setting.help.replace("|", "\\|")
        yield (
            f"| `{item.name}` | `{item.option(table)}` | {_default(item.default)} | {item.setting.unit} "
            f"| {_range(item)} | {text} |"
        )


def markdown() -> str:
    """Return docs/settings.md: one table per component and per nested table."""
    lines = [_HEAD]
    for part in declared(ExperimentConfig):
        tables: list[tuple[str, type, str | None, str]] = [
            (part.name, type(part.default), None, part.setting.help)
        ]
        tables += [
            (f"{part.name}.{item.name}", type(item.default), item.name, item.setting.help)
            for item in declared(type(part.default))
            if item.is_nested
        ]
        for title, cls, table, about in tables:
            lines += [
                f"\n## `{title}` ({cls.__name__}: {about})",
                "",
                "| field | option | default | unit | range | what it does |",
                "|---|---|---|---|---|---|",
                *_rows(cls, table),
            ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.stdout.write(markdown())
