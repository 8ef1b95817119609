"""The friction-limited tyre and the soil contact: bounded, monotone, invertible, never creating energy."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from rlsdrive.datatypes import DriveCommand, WheelSpeeds
from rlsdrive.sim.models import DRY_SAND, ICE_FRICTION, X80_PHYSICS
from rlsdrive.sim.robot import SimulatedRobot
from rlsdrive.sim.tyre import SoilContact, WheelState, dugoff_force, dugoff_slip, wheel_step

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
    assert s is not None and abs(s) < 1.0
    assert dugoff_force(s, c, mu) == pytest.approx(demand, abs=1e-9)


@given(st.floats(1.0, 3.0), stiffness, friction)
def test_no_slip_passes_more_than_the_friction_limit(excess: float, c: float, mu: float) -> None:
    assert dugoff_slip(excess * mu, c, mu) is None
    assert dugoff_slip(-excess * mu, c, mu) is None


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
        assert inverse is not None
        assert contact.force(inverse) == pytest.approx(f, abs=2e-3 * contact.limit)


def test_soil_traction_grows_with_slip() -> None:
    contact = _contact()
    forces = [contact.force(k / 100) for k in range(101)]
    assert all(a < b for a, b in itertools.pairwise(forces))
    assert contact.slip(contact.limit * 1.01) is None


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
    contact = robot.plant._contact_right
    assert contact.sliding and contact.ground_speed < 0.5 * 8.0 * 0.0855  # spinning


@pytest.mark.parametrize("surface", ["sand", "cement", "ice"])
def test_after_a_start_up_both_wheels_grip_at_the_steady_slip(surface: str) -> None:
    """However the start-up went (spinning on ice, near the soil's limit on sand), a wheel held at a
    steady speed ends gripping at the slip its resistance needs (`Plant.steady_slips`)."""
    robot = SimulatedRobot(surface, 0, ideal=True)
    robot.hold(DriveCommand(WheelSpeeds(6.0, 6.0), 4.0))
    plant = robot.plant
    wheels = plant.wheel_speeds
    rims = [rho * w for rho, w in zip(plant.loaded_radii, (wheels.right, wheels.left), strict=True)]
    slips = plant.steady_slips(plant.surface_at(0.0, 0.0), plant.surface_at(0.0, 0.0).rolling_resistance)
    for contact, rim, slip in zip((plant._contact_right, plant._contact_left), rims, slips, strict=True):
        assert not contact.sliding
        assert contact.ground_speed == pytest.approx(
            rim * (1.0 - slip), rel=5e-3
        )  # the rims differ: a little scrub
