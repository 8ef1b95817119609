"""`Frozen`: a value pickles as the call that makes it, checked again as it is loaded."""

from __future__ import annotations

import dataclasses
import math
import pickle

import pytest

from rlsdrive.datatypes import Pose
from rlsdrive.paths import thesis_path
from rlsdrive.run.batch import RunSpec, run_one
from rlsdrive.run.methods import Method
from rlsdrive.run.record import RunRecord
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.surface_presets import get_surface
from rlsdrive.values import Frozen


def test_every_frozen_class_can_be_rebuilt_from_its_fields() -> None:
    classes = [c for c in Frozen.__subclasses__() if c.__module__.startswith("rlsdrive.")]
    assert len(classes) >= 15
    for cls in classes:
        fields = dataclasses.fields(cls)  # type: ignore[arg-type]
        assert all(f.init and not f.kw_only for f in fields), cls.__name__


def test_a_run_record_comes_back_equal_from_a_pickle() -> None:
    record = run_one(RunSpec(Method.RLS_ROBUST, get_surface("carpet"), 3, thesis_path(), ExperimentConfig()))
    assert isinstance(record, RunRecord)
    again = pickle.loads(pickle.dumps(record))
    assert again == record and again is not record
    assert list(again.to_lines()) == list(record.to_lines())


def test_a_loaded_value_is_checked_again() -> None:
    """The constructor runs on load: a heading forced past pi is wrapped, a NaN refused."""
    pose = Pose(1.0, 2.0, 0.5)
    object.__setattr__(pose, "theta", 3 * math.pi)
    assert pickle.loads(pickle.dumps(pose)).theta == pytest.approx(math.pi)
    object.__setattr__(pose, "x", math.nan)
    with pytest.raises(ValueError, match=r"Pose\.x must be finite"):
        pickle.loads(pickle.dumps(pose))


def test_a_class_with_a_keyword_only_field_is_refused() -> None:
    @dataclasses.dataclass(frozen=True, slots=True)
    class Odd(Frozen):
        a: float
        b: float = dataclasses.field(default=0.0, kw_only=True)

    with pytest.raises(TypeError, match="Odd: Frozen needs every field a positional __init__ argument"):
        pickle.dumps(Odd(1.0, b=2.0))
