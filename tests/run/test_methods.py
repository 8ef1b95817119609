"""The methods table: every method has one row, and the runner builds what the row says."""

import ast
from pathlib import Path as FilePath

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
from rlsdrive.run.config import ExperimentConfig
from rlsdrive.run.methods import DEFAULT_METHODS, METHODS, REFERENCE_METHOD, Start, method_spec
from rlsdrive.run.simulate import simulate
from rlsdrive.sim.surface_presets import get_surface
from tests.kinematic_robot import KinematicRobot

SRC = FilePath(__file__).resolve().parents[2] / "src" / "rlsdrive"


def test_every_method_has_exactly_its_own_row() -> None:
    assert list(METHODS) == list(Method)
    assert all(spec.method is method for method, spec in METHODS.items())
    assert len({spec.colour for spec in METHODS.values()}) == len(METHODS)
    assert set(DEFAULT_METHODS) <= set(Method) and REFERENCE_METHOD in DEFAULT_METHODS


def test_the_rows_say_what_the_thesis_says() -> None:
    assert [m for m in Method if not m.replans] == [Method.OPEN_LOOP, Method.UMBMARK, Method.UMBMARK_SCALED]
    assert [m for m in Method if m.adapts] == [
        Method.RLS,
        Method.RLS_ROBUST,
        Method.RLS_INCREMENTS,
        Method.RLS_UMBMARK,
        Method.RLS_ROBUST_UMBMARK,
        Method.EKF_JOINT,
        Method.PURSUIT_RLS,
        Method.PURSUIT_RLS_ROBUST,
        Method.PURSUIT_EKF_JOINT,
    ]
    assert [m for m in Method if m.spec.localizer is not None] == [Method.EKF_JOINT, Method.PURSUIT_EKF_JOINT]
    assert [m for m in Method if m.spec.gated] == [
        Method.RLS,
        Method.RLS_INCREMENTS,
        Method.RLS_UMBMARK,
        Method.PURSUIT_RLS,
    ]
    assert [m for m in Method if m.spec.tracks] == [
        Method.PURSUIT,
        Method.PURSUIT_RLS,
        Method.PURSUIT_RLS_ROBUST,
        Method.PURSUIT_EKF_JOINT,
    ]
    # The four trackers differ only in the model: the same estimators as their turn-and-go twins.
    for tracker, twin in (
        (Method.PURSUIT_RLS, Method.RLS),
        (Method.PURSUIT_RLS_ROBUST, Method.RLS_ROBUST),
        (Method.PURSUIT_EKF_JOINT, Method.EKF_JOINT),
    ):
        assert tracker.spec.estimator is twin.spec.estimator and tracker.spec.localizer is twin.spec.localizer
    assert {m: m.spec.start for m in Method if m.spec.calibrated} == {
        Method.UMBMARK: Start.UMBMARK,
        Method.UMBMARK_SCALED: Start.UMBMARK_SCALED,
        Method.UMBMARK_FEEDBACK: Start.UMBMARK_SCALED,
        Method.RLS_UMBMARK: Start.UMBMARK_SCALED,
        Method.RLS_ROBUST_UMBMARK: Start.UMBMARK_SCALED,
    }
    assert Method("open-loop") is Method.OPEN_LOOP


def test_an_unknown_method_is_refused_with_the_choices() -> None:
    with pytest.raises(ValueError, match="unknown method 'sideways'; choose from open-loop, umbmark"):
        method_spec("sideways")
    with pytest.raises(ValueError, match="only a method with an estimator can be gated"):
        type(METHODS[Method.RLS])(Method.FEEDBACK, "x", "k", True, None, gated=True)


@pytest.mark.parametrize(
    ("method", "kind"),
    [
        (Method.RLS, KinematicRLS),
        (Method.RLS_ROBUST, RobustKinematicRLS),
        (Method.RLS_INCREMENTS, IncrementRLS),
    ],
)
def test_the_table_builds_each_estimator_and_the_navigator(method: Method, kind: type) -> None:
    config = ExperimentConfig(lam=0.97)
    initial = KinematicParams(1.01, 0.99, 1.02, 0.98)
    estimator = method.spec.build_estimator(X80PRO, config, initial, RawReading(Pose))
    assert type(estimator) is kind and isinstance(estimator, Estimator)
    assert estimator.params == initial
    controller = method.spec.build_controller(thesis_path(), X80PRO, config)
    assert isinstance(controller, TurnAndGoNavigator) and isinstance(controller, Controller)
    assert method_spec(Method.FEEDBACK).build_estimator(X80PRO, config, initial, RawReading(Pose)) is None


def test_the_increment_estimator_is_the_same_built_directly_or_by_the_runner() -> None:
    # One default (the seed's lambda = 0.99, delta = 0.01), whichever way it is built.
    true = KinematicParams(1.04, 0.97, 0.93, 0.96)
    runs = {}
    for name, estimator in (("runner", None), ("direct", IncrementRLS(X80PRO))):
        robot = KinematicRobot(params=true, position_noise=0.002, seed=4)
        record = run_experiment(Method.RLS_INCREMENTS, robot, robot, estimator=estimator, clock=robot)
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
    record = run_experiment(Method.RLS, robot, robot, controller=controller, clock=robot)
    assert len(controller.asked) == 2 and len(record.segments) == len(robot.commands) == 1
    assert [w.index for w in record.waypoints] == [0, 1]
    assert controller.asked[0] == KinematicParams.nominal()


def test_true_parameters_come_from_the_robot_that_ran() -> None:
    # A rigid-tyred robot (slip=False) has other true parameters than the preset rebuilt by name.
    record, robot = simulate(Method.RLS, get_surface("cement"), 3, robot_options={"slip": False})
    truth = record.true_params_along
    assert len(truth) == len(record.segments)
    assert truth[-1][1] == robot.true_params()
    slipping, _ = simulate(Method.RLS, get_surface("cement"), 3)
    assert slipping.true_params_along[-1][1] != truth[-1][1]


_METHOD_NAMES = {str(m) for m in Method}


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
