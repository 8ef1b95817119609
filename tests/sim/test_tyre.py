"""The friction-limited tyre and the soil contact: bounded, monotone, invertible, never creating energy."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from rlsdrive.datatypes import DriveCommand, WheelSpeeds
from rlsdrive.run.simulate import floor_resistance
from rlsdrive.sim.robot import SimulatedRobot
from rlsdrive.sim.robot_physics import X80_PHYSICS
from rlsdrive.sim.soil import SoilContact
from rlsdrive.sim.surface_presets import DRY_SAND, ICE_FRICTION
from rlsdrive.sim.tyre import (
    SkidState,
    WheelState,
    dugoff_force,
    dugoff_slip,
    skid_force,
    skid_slip,
    skid_step,
    wheel_step,
)

stiffness = st.floats(0.5, 50.0)
friction = st.floats(0.02, 1.5)
slip = st.floats(-0.999, 0.999)


@given(slip, stiffness, friction)
def test_dugoff_force_is_bounded_by_the_friction_limit(s: float, c: float, mu: float) -> None:
    assert abs(dugoff_force(s, c, mu)) <= mu * (1.0 + 1e-12)


@given(slip, slip, stiffness, friction)
def test_dugoff_force_grows_with_slip(a: float, b: float, c: float, mu: float) -> None:
    low, high = sorted((a, b))
    assert dugoff_force(low, c, mu) <= dugoff_force(high, c, mu) + 1e-12


@given(st.floats(-1.0, 1.0), stiffness, friction)
def test_dugoff_slip_inverts_the_force(share: float, c: float, mu: float) -> None:
    """The closed-form inverse (eq. T.2) against the forward curve (eq. T.1), both halves of it."""
    demand = 0.999 * share * mu
    s = dugoff_slip(demand, c, mu)
    assert not math.isnan(s) and abs(s) < 1.0
    assert dugoff_force(s, c, mu) == pytest.approx(demand, abs=1e-9)


@given(st.floats(1.0, 3.0), stiffness, friction)
def test_no_slip_passes_more_than_the_friction_limit(excess: float, c: float, mu: float) -> None:
    assert math.isnan(dugoff_slip(excess * mu, c, mu))
    assert math.isnan(dugoff_slip(-excess * mu, c, mu))


def test_dugoff_is_linear_below_half_the_limit() -> None:
    for s in (0.001, 0.01, 0.03):
        assert dugoff_force(s, 10.0, 0.8) == pytest.approx(10.0 * s / (1.0 - s), rel=1e-12)
    assert dugoff_force(0.2, 10.0, 0.8) < 10.0 * 0.2 / 0.8  # saturating beyond


def _contact(load: float = 13.0) -> SoilContact:
    return SoilContact(DRY_SAND, 2 * 0.0825, X80_PHYSICS.wheel_width, load)


def test_bekker_sinkage_carries_the_load() -> None:
    """Independent oracle: Bekker's pressure (k_c / b + k_phi) z^n integrated over the front half of
    the rim's circle, sunk z0 (eq. T.3), carries the wheel's load (Bekker's closed form approximates
    the circle by a parabola: within a few per cent at this sinkage)."""
    contact = _contact()
    soil, r, b, z0 = DRY_SAND, 0.0825, contact.width, contact.sinkage
    k = soil.k_c / b + soil.k_phi
    x0 = math.sqrt(2 * r * z0 - z0 * z0)
    steps = 20_000
    carried = 0.0
    for i in range(steps):
        x = (i + 0.5) * x0 / steps
        z = z0 - (r - math.sqrt(r * r - x * x))
        carried += b * k * max(z, 0.0) ** soil.n * x0 / steps
    assert carried == pytest.approx(contact.load, rel=0.05)


def test_bekker_compaction_is_the_work_of_sinking() -> None:
    """Independent path: R_c (eq. T.4) is the work of pressing a track b wide down to z0,
    b (k_c / b + k_phi) z0^(n+1) / (n + 1), per metre rolled."""
    contact = _contact()
    soil, b, z0 = DRY_SAND, contact.width, contact.sinkage
    work = b * (soil.k_c / b + soil.k_phi) * z0 ** (soil.n + 1) / (soil.n + 1)
    assert contact.compaction * contact.load == pytest.approx(work, rel=1e-9)


def test_the_more_loaded_wheel_rolls_harder_on_sand() -> None:
    light, heavy = _contact(10.0), _contact(16.0)
    assert heavy.sinkage > light.sinkage
    assert heavy.compaction > light.compaction  # R_c / W grows as W^(1/(2n+1))


@given(st.floats(-0.999, 0.999))
def test_soil_traction_is_bounded_odd_and_invertible(s: float) -> None:
    contact = _contact()
    f = contact.force(s)
    assert abs(f) <= contact.limit + 1e-12
    assert contact.force(-s) == pytest.approx(-f, abs=1e-15)
    inverse = contact.slip(f)
    if abs(f) < contact.limit * 0.999:
        assert not math.isnan(inverse)
        assert contact.force(inverse) == pytest.approx(f, abs=2e-3 * contact.limit)


def test_soil_traction_grows_with_slip() -> None:
    contact = _contact()
    forces = [contact.force(k / 100) for k in range(101)]
    assert all(a < b for a, b in itertools.pairwise(forces))
    assert math.isnan(contact.slip(contact.limit * 1.01))


states = st.builds(
    WheelState, st.floats(-2.0, 2.0), st.booleans(), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)
)


@given(
    st.floats(-1.0, 1.0),
    states,
    st.floats(-0.5, 0.5),
    st.floats(-2.0, 2.0),
    st.floats(0.02, 1.0),
    st.floats(0.5, 50.0),
)
def test_a_contact_never_passes_more_than_its_limit_nor_creates_energy(
    rim: float, previous: WheelState, resistance: float, inertia: float, mu: float, c: float
) -> None:
    """Whatever the wheel does, the contact's force is within its limit, and its power
    F (u - v) -- the work lost in the contact -- is never negative."""
    demand = resistance + inertia
    state = wheel_step(rim, previous, resistance, inertia, mu, dugoff_slip(demand, c, mu), 7.4, 0.005)
    assert abs(state.force) <= mu * (1.0 + 1e-12)
    assert state.force * (rim - state.ground_speed) >= -1e-12
    assert math.isfinite(state.ground_speed)


def _start_up(surface: str) -> tuple[float, float]:
    """Wheels commanded to full speed from rest, ideal floor: the robot's largest forward
    acceleration (m/s^2) over the first half second, and the rim speed there (m/s)."""
    robot = SimulatedRobot(surface, 0, ideal=True)
    robot.hold(DriveCommand(WheelSpeeds(8.0, 8.0), 0.5))
    times, xs = robot.plant.times, robot.plant.xs
    speeds = [(x1 - x0) / (t1 - t0) for t0, t1, x0, x1 in zip(times, times[1:], xs, xs[1:], strict=False)]
    accel = max(
        (v1 - v0) / (t1 - t0) for t0, t1, v0, v1 in zip(times, times[1:], speeds, speeds[1:], strict=False)
    )
    return accel, robot.plant.wheel_speeds.right * 0.0855


def test_on_ice_the_wheels_spin_and_the_robot_accelerates_at_the_friction_limit() -> None:
    """The drive wheels carry 70 % of the weight: no more than mu 0.7 g forward. Negative control:
    on cement the same command accelerates the robot far beyond that bound."""
    bound = ICE_FRICTION * (1.0 - X80_PHYSICS.caster_load_share) * 9.81
    ice, _ = _start_up("ice")
    cement, _ = _start_up("cement")
    assert ice <= bound * 1.02
    assert cement > 3.0 * bound
    robot = SimulatedRobot("ice", 0, ideal=True)
    robot.hold(DriveCommand(WheelSpeeds(8.0, 8.0), 0.3))
    contact = robot.plant.state.right
    assert contact.sliding and contact.ground_speed < 0.5 * 8.0 * 0.0855  # spinning


@pytest.mark.parametrize("surface", ["sand", "cement", "ice"])
def test_after_a_start_up_both_wheels_grip_at_the_steady_slip(surface: str) -> None:
    """However the start-up went (spinning on ice, near the soil's limit on sand), a wheel held at a
    steady speed ends gripping at the slip its resistance needs at that speed (`Plant.steady_slips`)."""
    robot = SimulatedRobot(surface, 0, ideal=True)
    robot.hold(DriveCommand(WheelSpeeds(6.0, 6.0), 4.0))
    plant = robot.plant
    wheels = plant.wheel_speeds
    rims = [rho * w for rho, w in zip(plant.loaded_radii, (wheels.right, wheels.left), strict=True)]
    floor = plant.surface_at(0.0, 0.0)
    speed = 0.5 * (plant.state.right.ground_speed + plant.state.left.ground_speed)
    slips = plant.steady_slips(floor, floor.rolling_resistance, speed)
    for contact, rim, slip in zip((plant.state.right, plant.state.left), rims, slips, strict=True):
        assert not contact.sliding
        assert contact.ground_speed == pytest.approx(
            rim * (1.0 - slip), rel=5e-3
        )  # the rims differ: a little scrub


compliance = st.floats(0.001, 0.1)
capacity = st.floats(0.05, 10.0)


@given(st.floats(-5.0, 5.0), compliance, capacity)
def test_the_side_force_is_bounded_odd_and_against_the_skid(v: float, k: float, a: float) -> None:
    force = skid_force(v, k, a)
    assert abs(force) <= a
    assert force * v <= 0.0
    assert skid_force(-v, k, a) == -force


@given(st.floats(-5.0, 5.0), st.floats(-5.0, 5.0), compliance, capacity)
def test_the_side_force_grows_with_the_skid(v: float, w: float, k: float, a: float) -> None:
    low, high = sorted((v, w))
    assert skid_force(low, k, a) >= skid_force(high, k, a)


@given(st.floats(-0.999, 0.999), compliance, capacity)
def test_skid_slip_inverts_the_side_force(share: float, k: float, a: float) -> None:
    v = skid_slip(share * a, k, a)
    assert not math.isnan(v)
    assert skid_force(v, k, a) == pytest.approx(share * a, abs=1e-9 * a)


def test_the_side_force_is_the_seeds_linear_skid_below_half_the_capacity() -> None:
    """The seed's plant: skid velocity -k a. Beyond the capacity, no skid passes the demand."""
    for demand in (-0.49, -0.1, 0.0, 0.2, 0.5):
        assert skid_slip(demand, 0.01, 1.0) == -0.01 * demand
    assert math.isnan(skid_slip(1.0, 0.01, 1.0))
    assert math.isnan(skid_slip(-1.3, 0.01, 1.0))


skids = st.builds(SkidState, st.floats(-2.0, 2.0), st.booleans(), st.floats(-1.0, 1.0))


@given(skids, st.floats(-20.0, 20.0), compliance, st.floats(0.0, 10.0))
def test_a_skid_step_never_passes_more_than_the_capacity_nor_creates_energy(
    previous: SkidState, demand: float, k: float, a: float
) -> None:
    """Gripping or sliding, the tyres' side force is within the capacity (what friction leaves) and
    against the skid velocity: their power is never positive."""
    state = skid_step(previous, demand, k, a, 0.005)
    assert math.isfinite(state.velocity)
    assert abs(state.force) <= a * (1.0 + 1e-12)
    assert state.force * state.velocity <= 1e-15


@given(st.floats(0.1, 5.0), compliance, st.floats(1.01, 3.0))
def test_beyond_the_capacity_the_body_slides_at_the_friction_deficit(
    a: float, k: float, excess: float
) -> None:
    """dv/dt = A - demand while the tyres pass their capacity A (Newton, independently)."""
    state = SkidState(-0.1, True, a)
    demand = excess * a
    after = skid_step(state, demand, k, a, 0.01)
    assert after.sliding
    assert after.velocity == pytest.approx(-0.1 + 0.01 * (a - demand), rel=1e-12)


def _arc(floor: str) -> tuple[SkidState, float]:
    """3 s on an arc (wheels 9 and 3 rad/s), ideal floor: the body's skid, and the linear skid -k a."""
    robot = SimulatedRobot(floor, 0, ideal=True)
    robot.hold(DriveCommand(WheelSpeeds(9.0, 3.0), 3.0))
    plant = robot.plant
    times, thetas = plant.times[-2:], plant.thetas[-2:]
    yaw_rate = (thetas[1] - thetas[0]) / (times[1] - times[0])
    wheels = plant.state.right.ground_speed, plant.state.left.ground_speed
    linear = 0.5 * sum(wheels)
    return plant.state.skid, -plant.surface_at(0.0, 0.0).lateral_compliance * linear * yaw_rate


def test_on_ice_a_fast_curve_slides_sideways_where_cement_holds_the_linear_skid() -> None:
    """A 0.5 m/s arc needs about 0.9 m/s^2 sideways; ice gives at most mu g x 0.7 = 0.69: the robot
    slides outwards, far beyond the linear skid. On cement (the control) it grips at -k a."""
    ice, linear_ice = _arc("ice")
    cement, linear_cement = _arc("cement")
    assert ice.sliding and ice.velocity < 5.0 * linear_ice < 0.0
    assert ice.force <= ICE_FRICTION * (1.0 - X80_PHYSICS.caster_load_share) * 9.81 * (1 + 1e-9)
    assert not cement.sliding
    assert cement.velocity == pytest.approx(linear_cement, rel=0.02)


def test_spinning_wheels_keep_little_side_grip() -> None:
    """Coulomb: a sliding contact's friction is against its slip velocity. At a start-up on ice the
    wheels spin far faster than the body skids sideways, so nearly all their friction drives forward
    and the body slides at the slightest yaw; on cement (the control) it grips."""
    side = ICE_FRICTION * (1.0 - X80_PHYSICS.caster_load_share) * 9.81
    for floor, sliding in (("ice", True), ("cement", False)):
        robot = SimulatedRobot(floor, 0, ideal=True)
        robot.hold(DriveCommand(WheelSpeeds(8.0, 8.0), 0.2))
        plant = robot.plant
        assert plant.state.skid.sliding is sliding
        if sliding:
            assert plant.state.right.sliding and plant.state.right.force > 0.99 * ICE_FRICTION
            assert abs(plant.state.skid.force) < 0.01 * side


def _cruise(floor: str, wheel_speed: float) -> tuple[float, float, float]:
    """(ground speed, rim speed, static load) of the right wheel after 4 s straight at `wheel_speed`."""
    robot = SimulatedRobot(floor, 0, ideal=True)
    robot.hold(DriveCommand(WheelSpeeds(wheel_speed, wheel_speed), 4.0))
    plant = robot.plant
    return plant.state.right.ground_speed, plant.loaded_radii[0] * wheel_speed, plant._loads[0]


def test_on_sand_the_wheels_slip_more_the_faster_they_go() -> None:
    """Bulldozing's inertia (eq. T.6): the steady slip at 8 rad/s is the one that passes the
    compaction plus rho b z0 v^2 / W, recomputed here; at 2 rad/s it is smaller. On cement (the
    control) the slip barely depends on speed."""
    ratios = {}
    for floor in ("sand", "cement"):
        for speed in (2.0, 8.0):
            ground, rim, _ = _cruise(floor, speed)
            ratios[floor, speed] = ground / rim
    sand = ratios["sand", 2.0] - ratios["sand", 8.0]
    cement = abs(ratios["cement", 2.0] - ratios["cement", 8.0])  # the rims' difference: a little scrub
    assert sand > 0.002
    assert sand > 10.0 * cement
    ground, rim, load = _cruise("sand", 8.0)
    contact = _contact(load)
    extra = DRY_SAND.density * X80_PHYSICS.wheel_width * contact.sinkage * ground**2 / load
    slip = contact.slip(0.01 + contact.compaction + extra)  # the sand preset's tyre losses: 0.01
    assert slip is not None
    assert ground == pytest.approx(rim * (1.0 - slip), rel=5e-3)


def test_the_motor_energy_on_sand_counts_the_compaction() -> None:
    """The record's rolling resistance on sand is the tyres' own plus both wheels' compaction
    resistance, load-weighted; on cement it is the preset's."""
    sand = SimulatedRobot("sand", 0)
    right, left = sand.plant._loads
    expected = 0.01 + (right * _contact(right).compaction + left * _contact(left).compaction) / (right + left)
    assert floor_resistance(sand).values == pytest.approx((expected,), rel=1e-12)
    cement = SimulatedRobot("cement", 0)
    assert floor_resistance(cement).values == (cement.surface.rolling_resistance,)


def test_the_tyres_together_never_pass_more_than_friction_allows() -> None:
    """On ice, a straight then hard turns, step by step: the drive wheels' forward forces and the side
    force together stay within mu times their load: each wheel's friction circle, summed (by the
    triangle inequality sqrt((sum |F_x,i|)^2 + F_y^2) <= sum sqrt(F_x,i^2 + F_y,i^2) <= mu sum N_i,
    F_y = m a_y the skid's). On the reference plant: the check looks at every step it takes."""
    robot = SimulatedRobot("ice", 0, ideal=True, plant="reference")
    plant = robot.plant
    loads = plant._loads
    mass = X80_PHYSICS.geometry.mass
    worst = [0.0]
    advance = plant._advance

    def checked(right: float, left: float, dt: float) -> None:
        advance(right, left, dt)
        forward = loads[0] * abs(plant.state.right.force) + loads[1] * abs(plant.state.left.force)
        side = mass * plant.state.skid.force
        worst[0] = max(worst[0], math.hypot(forward, side) / (ICE_FRICTION * (loads[0] + loads[1])))

    plant._advance = checked  # type: ignore[method-assign]
    top = X80_PHYSICS.geometry.max_wheel_speed
    robot.hold(DriveCommand(WheelSpeeds(0.6 * top, 0.6 * top), 2.0))
    for _ in range(3):
        robot.hold(DriveCommand(WheelSpeeds(top, -0.2 * top), 1.0))
        robot.hold(DriveCommand(WheelSpeeds(-0.2 * top, top), 1.0))
    assert 0.5 < worst[0] <= 1.0 + 1e-9
