"""The methods table: every method has one row, and the runner builds what the row says."""

import ast
import pickle
import re
from pathlib import Path

import pytest

from rlsdrive import KinematicParams, Method, run_experiment
from rlsdrive.control.turn_and_go import TurnAndGoNavigator
from rlsdrive.datatypes import X80PRO, Pose
from rlsdrive.estimation.increments import IncrementRLS
from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.estimation.robust import RobustKinematicRLS
from rlsdrive.localization import RawReading
from rlsdrive.paths import thesis_path
from rlsdrive.ports import Controller, Estimator
from rlsdrive.report.styles import PRESET_STYLES, colour, description
from rlsdrive.run.build import build_controller, build_estimator, implementation
from rlsdrive.run.methods import (
    CONTROLLERS,
    DEFAULT_METHODS,
    ESTIMATORS,
    PRESETS,
    REFERENCE_METHOD,
    MethodError,
    Start,
)
from rlsdrive.run.options import Parts, RobotSetup
from rlsdrive.run.simulate import RobotOptions, simulate
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.surface_presets import get_surface
from tests.kinematic_robot import KinematicRobot

SRC = Path(__file__).resolve().parents[2] / "src" / "rlsdrive"


PRESET = list(PRESETS.values())


def test_every_preset_is_a_distinct_composition_with_its_style() -> None:
    assert len(set(PRESET)) == len(PRESET) == 19
    assert all(Method.parse(name) is m and m.name == name for name, m in PRESETS.items())
    assert set(PRESET_STYLES) == set(PRESETS)
    assert len({colour(m) for m in PRESET}) == len(PRESET)
    assert set(DEFAULT_METHODS) <= set(PRESET) and REFERENCE_METHOD in DEFAULT_METHODS


def test_the_presets_say_what_the_thesis_says() -> None:
    assert [m for m in PRESET if not m.replans] == [Method.OPEN_LOOP, Method.UMBMARK, Method.UMBMARK_SCALED]
    assert [m for m in PRESET if m.adapts] == [
        Method.RLS,
        Method.RLS_ROBUST,
        Method.RLS_INCREMENTS,
        Method.RLS_UMBMARK,
        Method.RLS_ROBUST_UMBMARK,
        Method.EKF_JOINT,
        Method.PURSUIT_RLS,
        Method.PURSUIT_RLS_ROBUST,
        Method.PURSUIT_EKF_JOINT,
        Method.MPC_RLS,
        Method.MPC_RLS_ROBUST,
        Method.MPC_EKF_JOINT,
    ]
    assert [m for m in PRESET if m.own_localizer] == [
        Method.EKF_JOINT,
        Method.PURSUIT_EKF_JOINT,
        Method.MPC_EKF_JOINT,
    ]
    assert [m for m in PRESET if m.gated] == [
        Method.RLS,
        Method.RLS_INCREMENTS,
        Method.RLS_UMBMARK,
        Method.PURSUIT_RLS,
        Method.MPC_RLS,
    ]
    assert [m for m in PRESET if m.tracks] == [
        Method.PURSUIT,
        Method.PURSUIT_RLS,
        Method.PURSUIT_RLS_ROBUST,
        Method.PURSUIT_EKF_JOINT,
        Method.MPC,
        Method.MPC_RLS,
        Method.MPC_RLS_ROBUST,
        Method.MPC_EKF_JOINT,
    ]
    # The trackers differ only in the model: the same estimators as their turn-and-go twins.
    for tracker, twin in (
        (Method.PURSUIT_RLS, Method.RLS),
        (Method.PURSUIT_RLS_ROBUST, Method.RLS_ROBUST),
        (Method.PURSUIT_EKF_JOINT, Method.EKF_JOINT),
        (Method.MPC_RLS, Method.RLS),
        (Method.MPC_RLS_ROBUST, Method.RLS_ROBUST),
        (Method.MPC_EKF_JOINT, Method.EKF_JOINT),
    ):
        assert (tracker.estimator, tracker.localizer) == (twin.estimator, twin.localizer)
    assert {m: m.start for m in PRESET if m.calibrated} == {
        Method.UMBMARK: Start.UMBMARK,
        Method.UMBMARK_SCALED: Start.UMBMARK_SCALED,
        Method.UMBMARK_FEEDBACK: Start.UMBMARK_SCALED,
        Method.RLS_UMBMARK: Start.UMBMARK_SCALED,
        Method.RLS_ROBUST_UMBMARK: Start.UMBMARK_SCALED,
    }


def test_a_composition_no_preset_names_is_built_by_keyword_and_by_name() -> None:
    by_keyword = Method(controller="pursuit", estimator="rls-increments", start="umbmark-scaled")
    assert by_keyword == Method.parse("pursuit+rls-increments+umbmark-scaled")
    assert by_keyword.name == "pursuit+rls-increments+umbmark-scaled" and by_keyword not in PRESET
    assert (by_keyword.tracks, by_keyword.gated, by_keyword.calibrated) == (True, True, True)
    # A composition that a preset names takes the preset's name, whichever way it is written.
    assert Method.parse("feedback+rls+nominal") is not Method.RLS
    assert Method.parse("feedback+rls+nominal") == Method.RLS and str(Method("feedback", "rls")) == "rls"
    assert pickle.loads(pickle.dumps(by_keyword)) == by_keyword
    assert description(by_keyword).startswith("regulated pure pursuit")
    assert colour(by_keyword) not in {colour(m) for m in PRESET}


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("sideways", "unknown method 'sideways'; choose a preset (open-loop, umbmark"),
        ("pursuit+kalman", "unknown estimator 'kalman'; choose from none, rls, rls-robust"),
        ("zigzag+rls", "unknown controller 'zigzag'; choose from open-loop, feedback, pursuit"),
        ("feedback+rls+calibrated", "unknown start 'calibrated'; choose from nominal, umbmark"),
        ("open-loop+rls", "controller open-loop plays a series planned before the run: estimator rls"),
        ("feedback+rls+nominal+own", "estimator rls has no filter of its own to localize with"),
        ("feedback+ekf-joint+nominal+run", "estimator ekf-joint estimates with its own filter"),
        ("a+b+c+d+e", "at most controller+estimator+start+localizer"),
    ],
)
def test_a_method_that_cannot_be_composed_is_refused_naming_why(text: str, message: str) -> None:
    with pytest.raises(MethodError, match=re.escape(message)):
        Method.parse(text)


def test_every_part_names_a_class_that_builds_it() -> None:
    for part in (*CONTROLLERS.values(), *ESTIMATORS.values()):
        if part.implementation is not None:
            assert callable(implementation(part.implementation).from_settings), part.name
    own = [e.own_filter for e in ESTIMATORS.values() if e.own_filter]
    assert own and all(callable(implementation(o)) for o in own)


@pytest.mark.parametrize(
    ("method", "kind"),
    [
        (Method.RLS, KinematicRLS),
        (Method.RLS_ROBUST, RobustKinematicRLS),
        (Method.RLS_INCREMENTS, IncrementRLS),
    ],
)
def test_the_parts_build_each_estimator_and_the_navigator(method: Method, kind: type) -> None:
    config = ExperimentConfig.of(lam=0.97)
    initial = KinematicParams(1.01, 0.99, 1.02, 0.98)
    estimator = build_estimator(method, X80PRO, config, initial, RawReading(Pose))
    assert type(estimator) is kind and isinstance(estimator, Estimator)
    assert estimator.params == initial
    controller = build_controller(method, thesis_path(), X80PRO, config)
    assert isinstance(controller, TurnAndGoNavigator) and isinstance(controller, Controller)
    assert build_estimator(Method.FEEDBACK, X80PRO, config, initial, RawReading(Pose)) is None


def test_the_increment_estimator_is_the_same_built_directly_or_by_the_runner() -> None:
    # One default (the seed's lambda = 0.99, delta = 0.01), whichever way it is built.
    true = KinematicParams(1.04, 0.97, 0.93, 0.96)
    runs = {}
    for name, estimator in (("runner", None), ("direct", IncrementRLS(X80PRO))):
        robot = KinematicRobot(params=true, position_noise=0.002, seed=4)
        record = run_experiment(
            Method.RLS_INCREMENTS,
            robot,
            robot,
            robot=RobotSetup(clock=robot),
            parts=Parts(estimator=estimator),
        )
        runs[name] = record.estimates
    assert runs["runner"] == runs["direct"] and len(runs["runner"]) > 5
    paper_default = KinematicRLS(X80PRO, 1.0, 1.0)
    assert IncrementRLS(X80PRO).covariances[0][0, 0] != paper_default.covariances[0][0, 0]


class _TwoSpins:
    """A controller of our own: two spins on the spot towards waypoint 1, then done."""

    def __init__(self) -> None:
        self.asked: list[KinematicParams] = []
        self._inner = TurnAndGoNavigator(thesis_path(), X80PRO, replan=True)

    @property
    def finished(self) -> bool:
        return len(self.asked) >= 2

    def next_segment(self, pose, params):  # type: ignore[no-untyped-def]
        if self.finished:
            return None
        self.asked.append(params)
        return self._inner.next_segment(pose, params)


def test_the_runner_follows_any_controller_it_is_given() -> None:
    controller = _TwoSpins()
    robot = KinematicRobot()
    record = run_experiment(
        Method.RLS, robot, robot, robot=RobotSetup(clock=robot), parts=Parts(controller=controller)
    )
    assert len(controller.asked) == 2 and len(record.segments) == len(robot.commands) == 1
    assert [w.index for w in record.waypoints] == [0, 1]
    assert controller.asked[0] == KinematicParams.nominal()


def test_true_parameters_come_from_the_robot_that_ran() -> None:
    # A rigid-tyred robot (slip=False) has other true parameters than the preset rebuilt by name.
    record, robot = simulate(Method.RLS, get_surface("cement"), 3, robot_options=RobotOptions(slip=False))
    truth = record.true_params_along
    assert len(truth) == len(record.segments)
    assert truth[-1][1] == robot.true_params()
    slipping, _ = simulate(Method.RLS, get_surface("cement"), 3)
    assert slipping.true_params_along[-1][1] != truth[-1][1]


_METHOD_NAMES = set(PRESETS)


def _method_literals(tree: ast.AST) -> list[int]:
    """Lines where a method name is compared as a string (==, !=, in, not in)."""
    lines = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Compare):
            continue
        for operand in (node.left, *node.comparators):
            values = operand.elts if isinstance(operand, ast.Tuple | ast.List | ast.Set) else [operand]
            if any(isinstance(v, ast.Constant) and v.value in _METHOD_NAMES for v in values):
                lines.append(node.lineno)
    return lines


def test_no_module_compares_a_method_with_its_name() -> None:
    found = {
        str(file.relative_to(SRC)): lines
        for file in sorted(SRC.rglob("*.py"))
        if (lines := _method_literals(ast.parse(file.read_text(encoding="utf-8"))))
    }
    assert found == {}
    # Negative control: the check finds the comparisons this refactoring removed.
    assert _method_literals(ast.parse('if method == "umbmark" or m in ("rls", "x"): pass')) == [1, 1]


def test_each_part_of_a_composition_no_preset_names_does_its_share() -> None:
    from rlsdrive.sim.sensor_models import SENSORS
    from rlsdrive.studies.single_run import simulated_run
    from rlsdrive.studies.umbmark import umbmark_calibration

    def run(text: str) -> tuple[KinematicParams, KinematicParams, bool]:
        record, _ = simulated_run(text, "cement", 2, None, ExperimentConfig(), SENSORS)
        tracked = bool(record.segments) and all(s.track for s in record.segments)
        return record.header.initial_params, record.estimates[-1][1], tracked

    calibration = umbmark_calibration(get_surface("cement"), 2)  # the calibration, made apart
    start, estimate, tracked = run("pursuit+rls-increments+umbmark-scaled")
    assert start == calibration.scaled_params and tracked
    # each part changed, the run changes where that part acts
    assert run("pursuit+rls-increments+nominal")[0] == KinematicParams.nominal()
    assert run("pursuit+rls+umbmark-scaled")[0] == start
    assert run("pursuit+rls+umbmark-scaled")[1] != estimate
    assert not run("feedback+rls-increments+umbmark-scaled")[2]
