"""Write docs/settings.md's table from the declarations: ``python -m rlsdrive.settings.table``."""

from __future__ import annotations

import enum
import sys
from collections.abc import Iterator

from rlsdrive.settings.declare import Declared, declared, shown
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
    return spec.interval or "any"


def _rows(cls: type, table: str | None) -> Iterator[str]:
    for item in declared(cls):
        if item.is_nested:
            continue
        text = item.setting.help.replace("|", "\\|")
        yield (
            f"| `{item.name}` | `{item.option(table)}` | {shown(item.default)} | {item.setting.unit} "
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
