"""Settings declared once: every field has its help, and the CLI, the checks and the docs follow it."""

from __future__ import annotations

import argparse
import dataclasses
import enum
import re
from pathlib import Path

import pytest

from rlsdrive.cli.options import add_settings, config_from, setting_options
from rlsdrive.cli.parser import build_parser
from rlsdrive.settings import ExperimentConfig
from rlsdrive.settings.declare import declared, from_dict, setting, to_dict, validate
from rlsdrive.settings.table import markdown
from rlsdrive.sim.settings import SimulatorSettings

DOCS = Path(__file__).resolve().parents[1] / "docs" / "settings.md"


def _classes() -> list[type]:
    found: list[type] = [ExperimentConfig, SimulatorSettings]
    for cls in list(found):
        for item in declared(cls):
            if item.is_nested:
                found.append(type(item.default))
                found += [type(i.default) for i in declared(type(item.default)) if i.is_nested]
    return found


def test_every_setting_has_its_help_and_a_unit_where_it_is_a_quantity() -> None:
    classes = _classes()
    assert len(classes) == 9  # the experiment, its four components, the filter, two trackers, the simulator
    for cls in classes:
        for item in declared(cls):
            assert item.setting.help.strip(), f"{cls.__name__}.{item.name} has no help"
            if isinstance(item.default, float) and not isinstance(item.default, bool):
                assert item.setting.unit or item.setting.low is not None or item.setting.positive, item.name


def test_a_field_declared_without_its_help_is_refused() -> None:
    @dataclasses.dataclass(frozen=True)
    class Loose:
        gain: float = 1.0  # negative control: a plain field, no declaration

    with pytest.raises(TypeError, match=r"Loose.gain is not declared with setting\(\) or nested\(\)"):
        list(declared(Loose))
    with pytest.raises(ValueError, match="a setting needs its help text"):
        setting(1.0, "")


def _parsed(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_settings(parser)
    return parser.parse_args(argv)


def test_the_options_default_to_the_fields_defaults() -> None:
    assert config_from(_parsed([])) == ExperimentConfig()


def _other_value(item_default: object, low: float | None, high: float | None) -> str | None:
    """A valid value other than the default, as typed, or None for a flag."""
    if isinstance(item_default, bool):
        return None
    if isinstance(item_default, enum.Enum):
        members = [m for m in type(item_default) if m is not item_default]
        return str(members[0].value)
    if isinstance(item_default, int):
        return str(item_default + 1)
    value = float(item_default) * 0.9  # type: ignore[arg-type]
    if low is not None and value <= low:
        value = float(item_default) + (1e-6 if high is None else (high - float(item_default)) / 2)  # type: ignore[arg-type]
    return repr(value)


def test_each_option_changes_its_own_field_and_nothing_else() -> None:
    # The drift check: an option and its field stay one; a changed value lands where it is declared.
    defaults = to_dict(ExperimentConfig())
    seen = 0
    for option in setting_options():
        item = option.item
        typed = _other_value(item.default, item.setting.low, item.setting.high)
        argv = [option.flag] if typed is None else [option.flag, typed]
        try:
            changed = to_dict(config_from(_parsed(argv)))
        except ValueError:
            continue  # a cross-check between two fields (history > latency, min <= max lookahead)
        where = [option.part] + ([option.table] if option.table else [])
        table_before, table_after = defaults, changed
        for key in where:
            table_before, table_after = table_before[key], table_after[key]
        differing = {k for k in table_before if table_before[k] != table_after[k]}
        assert differing == {item.name}, option.flag
        seen += 1
    assert seen >= 45


def test_the_cli_takes_every_setting_of_run_compare_bench_and_dashboard() -> None:
    parser = build_parser()
    flags = {option.flag for option in setting_options()}
    assert len(flags) == len(list(setting_options()))  # one option per setting, none shared
    for command in ("run", "compare", "bench", "dashboard"):
        sub = parser._subparsers._group_actions[0].choices[command]  # type: ignore[union-attr]
        taken = {flag for action in sub._actions for flag in action.option_strings}
        assert flags <= taken, (command, sorted(flags - taken))


def test_a_value_out_of_range_is_refused_naming_the_field_and_its_unit() -> None:
    refusal = "NavigatorSettings.arrival_tolerance must be in [0, 1], got 2.0 m"
    with pytest.raises(ValueError, match=re.escape(refusal)):
        ExperimentConfig.of(arrival_tolerance=2.0)
    refusal = "EstimatorSettings.speed_measure must be one of signed, unsigned, arc"
    with pytest.raises(ValueError, match=re.escape(refusal)):
        ExperimentConfig.of(speed_measure="sideways")
    with pytest.raises(ValueError, match=r"NavigatorSettings\.heading_hold must be true or false"):
        ExperimentConfig.of(heading_hold=1)
    with pytest.raises(ValueError, match="no setting 'lamda'; the settings: linear_speed"):
        ExperimentConfig.of(lamda=0.9)
    with pytest.raises(SystemExit):
        _parsed(["--lam", "1.5"])


def test_settings_round_trip_and_old_flat_records_still_read() -> None:
    config = ExperimentConfig.of(lam=0.95, localization="ekf", control_rate=40.0)
    assert ExperimentConfig.from_dict(to_dict(config)) == config
    flat = {"lam": 0.95, "localization": "ekf", "control_rate": 40.0, "ekf": to_dict(config.localizer.ekf)}
    assert ExperimentConfig.from_dict(flat) == config
    with pytest.raises(ValueError, match="EstimatorSettings has no setting 'gain'"):
        from_dict(type(config.estimator), {"gain": 1.0})
    validate(config)  # idempotent on a valid value


def test_the_docs_table_is_generated_from_the_declarations() -> None:
    regenerate = "run: python -m rlsdrive.settings.table > docs/settings.md"
    assert DOCS.read_text(encoding="utf-8") == markdown(), regenerate
    for option in setting_options():
        assert f"`{option.flag}`" in markdown()
