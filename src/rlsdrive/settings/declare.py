"""Declare a setting once: its default, unit, range and help, in the field that holds it.

A settings class is a frozen dataclass whose fields are made by `setting`
(a number, a flag or a choice) or `nested` (another settings class). From
that one declaration come:

- the check: `validate` refuses a value outside its range or choices, naming
  the class, the field and its unit (``EstimatorSettings.lam must be in
  [0.5, 1], got 1.5``), called by each class's ``__post_init__``;
- the command line: `rlsdrive.cli.options` makes one option per field, its
  type, default and ``--help`` text from the declaration;
- the docs: ``python -m rlsdrive.settings.table`` writes docs/settings.md.

This is diff_drive_controller's generate_parameter_library idea (a
parameter's type, default, bounds and description written once) with
dataclass field metadata, which the standard library already has.
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

from rlsdrive import checks

__all__ = [
    "Declared",
    "Setting",
    "checked",
    "declared",
    "from_dict",
    "nested",
    "setting",
    "to_dict",
    "validate",
]

_KEY = "rlsdrive.setting"
_T = TypeVar("_T")


@dataclass(frozen=True, slots=True)
class Setting:
    """What a field declares besides its name and default.

    Attributes
    ----------
    help : str
        One line for ``--help`` and the docs, without the default (added where shown).
    unit : str
        The unit its values are in ("" for a pure number, a flag or a choice).
    low, high : float or None
        The range of a number (None: unbounded that side).
    low_open, high_open : bool
        Whether an end of the range is excluded.
    positive : bool
        Shorthand for a number > 0 with no upper bound.
    flag : str or None
        The command-line option when it is not ``--<field-name>`` (kept for
        options older than their field, such as ``--no-guard``).
    several : bool
        A choice the comparison takes several of, comma-separated (``--localization raw,ekf``).
    choices : tuple of str
        The names a text field takes (an enum field's choices are its members).
    """

    help: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    positive: bool = False
    flag: str | None = None
    several: bool = False
    choices: tuple[str, ...] = ()

    @property
    def interval(self) -> str:
        """Its range as written: ``> 0``, ``[0, 1]``, ``(0, 3.14159)``; "" when unbounded."""
        if self.positive:
            return "> 0"
        if self.low is None and self.high is None:
            return ""
        low = "-inf" if self.low is None else f"{self.low:g}"
        high = "inf" if self.high is None else f"{self.high:g}"
        return f"{'(' if self.low_open else '['}{low}, {high}{')' if self.high_open else ']'}"


def shown(value: object) -> str:
    """Return a setting's value as the help and the docs write it (a choice's name, 6 digits)."""
    if isinstance(value, enum.Enum):
        return str(value.value)
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value).lower() if isinstance(value, bool) else str(value)


def setting(
    default: Any,
    help: str,
    unit: str = "",
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    positive: bool = False,
    flag: str | None = None,
    several: bool = False,
    choices: tuple[str, ...] = (),
) -> Any:
    """Make a dataclass field declared once: default, help, unit and range."""
    if not help:
        raise ValueError("a setting needs its help text")
    declaration = Setting(help, unit, low, high, low_open, high_open, positive, flag, several, choices)
    return dataclasses.field(default=default, metadata={_KEY: declaration})


def nested(factory: type, help: str) -> Any:
    """Make a field holding another settings class (its own fields declared there)."""
    return dataclasses.field(default_factory=factory, metadata={_KEY: Setting(help)})


@dataclass(frozen=True, slots=True)
class Declared:
    """One declared field of a settings class: the field, its declaration, its default."""

    field: dataclasses.Field[Any]
    setting: Setting
    default: Any

    @property
    def name(self) -> str:
        """The field's name."""
        return self.field.name

    def option(self, table: str | None = None) -> str:
        """Return its command-line option: ``--<name>`` (a nested table's fields ``--<table>-<name>``),
        ``--no-<name>`` for a flag on by default, or the declared `Setting.flag`."""
        if self.setting.flag:
            return f"--{self.setting.flag}"
        name = (self.name if table is None else f"{table}_{self.name}").replace("_", "-")
        return f"--no-{name}" if self.default is True else f"--{name}"

    @property
    def is_nested(self) -> bool:
        """Whether the field holds another settings class."""
        return self.field.default_factory is not dataclasses.MISSING


def declared(cls: type) -> Iterator[Declared]:
    """Yield each field of the settings class `cls` with its declaration, in order.

    Raises
    ------
    TypeError
        A field was declared without `setting` or `nested` (no help, no unit).
    """
    for f in dataclasses.fields(cls):
        declaration = f.metadata.get(_KEY)
        if declaration is None:
            raise TypeError(f"{cls.__name__}.{f.name} is not declared with setting() or nested()")
        default = f.default if f.default_factory is dataclasses.MISSING else f.default_factory()
        yield Declared(f, declaration, default)


def validate(value: Any) -> None:
    """Check every declared field of `value`; turn a choice's text into its enum member.

    A bool stands for a flag and nothing else; an integer field takes whole
    numbers only; an enum field takes its members or their names.
    """
    owner = type(value).__name__
    for item in declared(type(value)):
        current = getattr(value, item.name)
        if item.is_nested:
            if type(current) is not type(item.default):
                kind = type(item.default).__name__
                raise ValueError(f"{owner}.{item.name} must be a {kind}, got {checks.shown(current)}")
        else:
            object.__setattr__(value, item.name, checked(owner, item, current))


def checked(owner: str, item: Declared, current: Any) -> Any:
    """Return `current` as the field `item` of `owner` holds it, or raise `ValueError` naming both."""
    default, spec = item.default, item.setting
    if isinstance(default, enum.Enum):
        return _choice(owner, item.name, type(default), current)
    if spec.choices:
        if current not in spec.choices:
            names = ", ".join(spec.choices)
            raise ValueError(f"{owner}.{item.name} must be one of {names}, got {checks.shown(current)}")
        return current
    if isinstance(default, bool):
        if not isinstance(current, bool):
            raise ValueError(f"{owner}.{item.name} must be true or false, got {checks.shown(current)}")
        return current
    if isinstance(default, int):
        high = int(spec.high) if spec.high is not None else checks.MAX_SEED
        checks.whole(owner, item.name, current, int(spec.low or 0), high)
        return current
    _number(owner, item.name, checks.real(owner, item.name, current, spec.unit), spec)
    return current


def _choice(owner: str, name: str, kind: type[enum.Enum], current: object) -> enum.Enum:
    try:
        return kind(current)
    except ValueError:
        names = ", ".join(str(m.value) for m in kind)
        raise ValueError(f"{owner}.{name} must be one of {names}, got {checks.shown(current)}") from None


def _number(owner: str, name: str, current: float, spec: Setting) -> None:
    if spec.positive:
        checks.positive(owner, name, current, spec.unit)
    elif spec.low is not None or spec.high is not None:
        low = -float("inf") if spec.low is None else spec.low
        high = float("inf") if spec.high is None else spec.high
        checks.in_range(
            owner, name, current, low, high, spec.unit, low_open=spec.low_open, high_open=spec.high_open
        )
    else:
        checks.finite(owner, name, current, spec.unit)


def to_dict(value: Any) -> dict[str, Any]:
    """Return a settings value as a plain JSON-ready dict (a choice by its name, nested ones nested)."""
    data: dict[str, Any] = {}
    for item in declared(type(value)):
        current = getattr(value, item.name)
        if item.is_nested:
            data[item.name] = to_dict(current)
        elif isinstance(current, enum.Enum):
            data[item.name] = str(current.value)
        else:
            data[item.name] = current
    return data


def from_dict(cls: type[_T], data: Mapping[str, Any]) -> _T:
    """Rebuild a settings value from `to_dict`'s dict; a field it lacks gets its default.

    Raises
    ------
    ValueError
        A key that is no field of `cls` (named, with the fields), or a value its check refuses.
    """
    if not isinstance(data, Mapping):
        raise ValueError(f"{cls.__name__} must be a table of settings, got {checks.shown(data)}")
    items = {item.name: item for item in declared(cls)}
    unknown = sorted(set(data) - set(items))
    if unknown:
        raise ValueError(f"{cls.__name__} has no setting {unknown[0]!r}; its settings: {', '.join(items)}")
    values = {
        name: from_dict(type(items[name].default), given) if items[name].is_nested else given
        for name, given in data.items()
    }
    return cls(**values)
