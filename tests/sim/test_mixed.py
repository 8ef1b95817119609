import math

import pytest

from rlsdrive.datatypes import X80PRO, DriveCommand, Pose, WheelSpeeds
from rlsdrive.paths import get_path, warehouse_path
from rlsdrive.sim import SimulatedRobot
from rlsdrive.sim.surface import ZonedSurface
from rlsdrive.sim.surface_presets import get_surface, surfaces


def test_mixed_floor_bands() -> None:
    mixed = get_surface("mixed")
    assert isinstance(mixed, ZonedSurface)
    names = [mixed.surface_at(x, 3.0).name for x in (0.0, 10.9, 11.0, 21.9, 22.0, 30.0, 33.0, -0.1)]
    assert names == ["carpet", "carpet", "cement", "cement", "plywood", "plywood", "carpet", "plywood"]
    assert mixed.surfaces[0] is surfaces()["carpet"]


def test_the_plant_feels_the_floor_it_is_on() -> None:
    robot = SimulatedRobot("mixed", 0, ideal=True)
    on_carpet = robot.plant.loaded_radii
    robot.place(Pose(15.0, 0.0, 0.0))
    on_cement = robot.plant.loaded_radii
    assert on_carpet[0] < on_cement[0]  # the wheels sink into carpet
    assert robot.plant.wheel_geometry(surfaces()["cement"])[:2] == on_cement


def test_effective_params_match_steady_driving() -> None:
    robot = SimulatedRobot("plywood", 0, ideal=True)
    truth = robot.plant.effective_params(robot.surface)
    speed = 6.0
    robot.drive(DriveCommand(WheelSpeeds(speed, speed), 4.0))
    travelled = robot.true_pose().x
    # alpha + beta from the distance of a straight run (ramps and stop included).
    assert travelled == pytest.approx(
        (truth.alpha + truth.beta) / 2 * X80PRO.wheel_radius * speed * 4.0, rel=3e-3
    )
    robot = SimulatedRobot("plywood", 0, ideal=True)
    robot.drive(DriveCommand(WheelSpeeds(5.0, -5.0), 0.5))
    turned = robot.true_pose().theta
    expected = (truth.gamma + truth.psi) * X80PRO.wheel_radius * 5.0 / X80PRO.wheel_separation * 0.5
    assert turned == pytest.approx(expected, rel=0.02)


def test_warehouse_path() -> None:
    path = get_path("warehouse")
    assert path.length == pytest.approx(300.0)
    assert len(path.waypoints) == 61
    assert path.waypoints[0] == path.waypoints[-1]
    assert max(p.x for p in path.waypoints) == 30.0 and max(p.y for p in path.waypoints) == 15.0
    legs = [a.distance_to(b) for a, b in zip(path.waypoints, path.waypoints[1:], strict=False)]
    assert all(math.isclose(leg, 5.0) for leg in legs)
    assert warehouse_path(loops=1).length == pytest.approx(150.0)
    with pytest.raises(ValueError, match="loops"):
        warehouse_path(loops=0)
