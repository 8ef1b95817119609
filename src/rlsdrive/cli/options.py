"""The settings' command-line options, made from their declarations (`rlsdrive.settings.declare`).

Every field of `ExperimentConfig`'s components is one option: ``--lam``,
``--arrival-tolerance``, ...; the fields of a nested table carry its name,
``--ekf-gate``, ``--pursuit-lookahead-dist``. Its type, range, default and
help come from the field; `config_from` reads them back into the settings.
Nothing here names a setting.
"""

from __future__ import annotations

import argparse
import dataclasses
import enum
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from rlsdrive.cli import types
from rlsdrive.settings import ExperimentConfig
from rlsdrive.settings.declare import Declared, checked, declared, shown

__all__ = ["SettingOption", "add_fields", "add_settings", "config_from", "setting_options"]


@dataclass(frozen=True, slots=True)
class SettingOption:
    """One setting as an option: where it lives in the config, its field, and its flag."""

    part: str
    table: str | None
    owner: type
    item: Declared

    @property
    def dest(self) -> str:
        """The attribute of the parsed arguments that holds it."""
        return self.item.name if self.table is None else f"{self.table}_{self.item.name}"

    @property
    def flag(self) -> str:
        """The option as typed."""
        return self.item.option(self.table)


def setting_options() -> Iterator[SettingOption]:
    """Yield every setting of `ExperimentConfig` as an option, component by component."""
    for part in declared(ExperimentConfig):
        cls = type(part.default)
        for item in declared(cls):
            if item.is_nested:
                for inner in declared(type(item.default)):
                    yield SettingOption(part.name, item.name, type(item.default), inner)
            else:
                yield SettingOption(part.name, None, cls, item)


def _help(option: SettingOption, default: str = "default") -> str:
    """Return the option's help: the field's, with its range, unit, choices and `default` (the label)."""
    item = option.item
    spec = item.setting
    if isinstance(item.default, bool):
        return spec.help
    interval = item.setting.interval
    facts = [interval if interval.startswith(">") else f"in {interval}" if interval else "", spec.unit]
    choices = [str(m.value) for m in type(item.default)] if isinstance(item.default, enum.Enum) else []
    if choices or spec.choices:
        facts.append("choices: " + ",".join(choices or spec.choices))
    facts.append(f"{default}: {shown(item.default)}")
    return f"{spec.help} ({'; '.join(f for f in facts if f)})"


def _parse(option: SettingOption) -> Callable[[str], Any]:
    """Return the option's type: the text read as the field's type, then checked by its declaration."""
    item, owner = option.item, option.owner.__name__

    def parse(text: str) -> Any:
        default = item.default
        if isinstance(default, enum.Enum) or item.setting.choices:
            value: Any = text
        elif isinstance(default, int):
            try:
                value = int(text)
            except ValueError:
                raise argparse.ArgumentTypeError(f"must be a whole number, got {text}") from None
        else:
            value = types.finite_number(text)
        try:
            return checked(owner, item, value)
        except ValueError as error:  # argparse names the option: the field's name is left out
            raise argparse.ArgumentTypeError(str(error).removeprefix(f"{owner}.{item.name} ")) from None

    return parse


def _several(one: Callable[[str], Any], name: str) -> Callable[[str], list[Any]]:
    def parse(text: str) -> list[Any]:
        names = [part.strip() for part in text.split(",") if part.strip()]
        if not names:
            raise argparse.ArgumentTypeError(f"no {name} given")
        if len(set(names)) != len(names):
            raise argparse.ArgumentTypeError(f"each {name} once, got {text!r}")
        return [one(part) for part in names]

    return parse


_TITLES = {
    "navigator": "navigator (defaults: the thesis's legs; every addition off)",
    "estimator": "estimator (defaults: the thesis's table 4.1)",
    "localizer": "localizer",
    "tracker": "tracker (the pursuit methods)",
}


def _metavar(item: Declared) -> str:
    if isinstance(item.default, enum.Enum):
        return "{" + ",".join(str(m.value) for m in type(item.default)) + "}"
    if item.setting.choices:
        return "{" + ",".join(item.setting.choices) + "}"
    return "N"


def add_settings(parser: argparse.ArgumentParser) -> None:
    """Add every setting's option to `parser`, one group per component."""
    groups: dict[str, Any] = {}
    for option in setting_options():
        if option.part not in groups:
            groups[option.part] = parser.add_argument_group(_TITLES.get(option.part, option.part))
        group, item = groups[option.part], option.item
        if isinstance(item.default, bool):
            action = "store_false" if item.default else "store_true"
            group.add_argument(option.flag, dest=option.dest, action=action, help=_help(option))
        elif item.setting.several:
            group.add_argument(
                option.flag,
                dest=option.dest,
                type=_several(_parse(option), item.name),
                default=[item.default],
                metavar=_metavar(item),
                help=_help(option),
            )
        else:
            group.add_argument(
                option.flag,
                dest=option.dest,
                type=_parse(option),
                default=item.default,
                metavar=_metavar(item),
                help=_help(option),
            )


def add_fields(
    parser: argparse.ArgumentParser, cls: type, names: tuple[str, ...], default: Any = None
) -> None:
    """Add the options of the named fields of the settings class `cls` (the simulator's); `default`,
    where given, is this command's default instead of the field's (its help says so)."""
    for item in declared(cls):
        if item.name in names:
            if default is not None:  # this command's own default, checked as the field's values are
                item = dataclasses.replace(item, default=checked(cls.__name__, item, default))
            option = SettingOption("", None, cls, item)
            text = _help(option, "default" if default is None else "default here")
            parser.add_argument(
                option.flag, dest=option.dest, type=_parse(option), default=item.default, help=text
            )


def config_from(args: argparse.Namespace, first: bool = True) -> ExperimentConfig:
    """Read the settings' options back into an `ExperimentConfig` (of several values, the first).

    Raises
    ------
    ValueError
        Settings that do not go together (their classes' own cross-checks).
    """
    config = ExperimentConfig()
    parts: dict[str, dict[str, Any]] = {}
    tables: dict[tuple[str, str], dict[str, Any]] = {}
    for option in setting_options():
        value = getattr(args, option.dest)
        if option.item.setting.several:
            value = value[0] if first else value
        if option.table is None:
            parts.setdefault(option.part, {})[option.item.name] = value
        else:
            tables.setdefault((option.part, option.table), {})[option.item.name] = value
    for (part, table), values in tables.items():
        parts.setdefault(part, {})[table] = type(getattr(getattr(config, part), table))(**values)
    return ExperimentConfig(**{part: type(getattr(config, part))(**values) for part, values in parts.items()})
