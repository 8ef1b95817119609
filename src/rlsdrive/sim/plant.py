"""The simulated differential-drive plant: motors, loaded wheels, slip, skid.

State: pose (x, y, theta) and wheel speeds (omega_R, omega_L). Every step dt:

1. Motors: each wheel speed tracks its command (whole counts/s, clipped at the
   top speed) with a first-order lag tau, its rate clipped at the acceleration
   limit.
2. Rim speed of each loaded wheel, u_i = rho_i omega_i, with the loaded radius
   rho_i = r_i (1 + e_i) - N_i / k_c.
3. Longitudinal force each wheel must transmit: rolling resistance, the
   inertia of its share of the robot, and the scrubbing resistance of a turn:
   F_i = c_rr,i N_i sgn(u_i) + (m/2) du_i/dt +/- c_turn N_i tanh(w_kin / w_0).
   On a soil, c_rr,i adds the wheel's compaction resistance R_c(N_i) / N_i
   (Bekker) and the bulldozed sand's inertia R_v(v_i) / N_i (`rlsdrive.sim.soil`).
4. The slip that passes F_i on the contact's curve (Dugoff's tyre on a rigid
   floor, friction-limited at mu N_i; the soil's shear traction on sand),
   ground speed v_i = u_i - s_i |u_i|. Beyond the curve's limit the wheel
   slides: it passes the limit and the ground speed follows the robot's
   dynamics until it grips again (`wheel_step`). The floor field f scales c_rr
   by (1 + sigma f) and the grip (C_s, mu) by (1 - sigma_grip f) under each wheel.
5. Body motion on the effective wheelbase b_e = b (1 + spread):
   V = (v_R + v_L) / 2, w = (v_R - v_L) / b_e, plus a lateral skid velocity
   from the lateral acceleration a = V w + d_cm dw/dt at the axle: -k_lat a
   while the tyres grip (the seed's plant), saturating on Dugoff's shape at
   the side force friction leaves after the driving forces, sliding beyond
   (`skid_step`).
6. Exact-arc integration of the pose over dt.

One step is `advance`, a pure function of the state (`PlantState`), the
robot's and the floor's constants (`Chassis`, `Ground`) and the command:
`Plant` runs it in Python, the readable reference; `rlsdrive.sim.compiled`
compiles the same function with numba for campaigns.

See `docs/simulation.md` for the derivation and the preset values.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from typing import NamedTuple

from rlsdrive.angles import angle_diff, wrap_angle
from rlsdrive.datatypes import KinematicParams, Pose, WheelSpeeds
from rlsdrive.dither import DitherState, dither_slices
from rlsdrive.kinematics import arc_from_heading
from rlsdrive.sim.arrays import Floats, Rows
from rlsdrive.sim.floor import FloorField, wave_sum
from rlsdrive.sim.robot_physics import RobotPhysics
from rlsdrive.sim.soil import SoilContact, bulldozing, table_slip
from rlsdrive.sim.surface import Floor, Surface, ZonedSurface, band_index
from rlsdrive.sim.tyre import SKID_AT_REST, SkidState, WheelState, dugoff_slip, skid_step, wheel_step

__all__ = [
    "Chassis",
    "Ground",
    "Plant",
    "PlantState",
    "advance",
    "is_at_rest",
    "motor_step",
    "quantised",
    "ticks",
]

_SETTLED = 0.01  # rad/s: a wheel slower than this after a stop is at rest
MAX_SETTLE = 5.0  # s: a stop that takes longer than this is a simulator fault
_TURN_RATE_SCALE = 0.2  # rad/s: yaw rate at which the turn scrub is fully developed
_GRIPPING = WheelState(0.0, False, 0.0, 0.0)
_SLIP_FLOOR = 1e-6  # m/s: a slip velocity below this has no direction; the friction circle holds
_NO_SHARE = 1e-9  # a sliding contact whose forward share is below this passes no forward force


class PlantState(NamedTuple):
    """The plant's state after a step: pose (m, rad), wheel speeds (rad/s), wheel rotations since the
    start (rad), yaw rate (rad/s), both contacts and the lateral skid."""

    x: float
    y: float
    theta: float
    w_right: float
    w_left: float
    turned_right: float
    turned_left: float
    yaw_rate: float
    right: WheelState
    left: WheelState
    skid: SkidState


class Chassis(NamedTuple):
    """The robot's constants one step needs: static wheel loads (N), half its mass (kg), the motors'
    lag (s) and acceleration limit (rad/s^2), the centre of mass ahead of the axle (m), and each drive
    wheel's share of the side force per unit mu (N_i / m, m/s^2)."""

    load_right: float
    load_left: float
    half_mass: float
    time_constant: float
    max_acceleration: float
    com_offset: float
    side_share_right: float
    side_share_left: float


class Ground(NamedTuple):
    """One surface as this robot's wheels meet it: loaded radii and effective wheelbase (m), the
    surface's coefficients (`Surface`), the tyres' slip stiffnesses, and on a soil (`soil`) each
    wheel's compaction (R_c / W), sand inertia (rho b z0, kg/m^2), traction limit and slip table."""

    rho_right: float
    rho_left: float
    wheelbase: float
    rolling_resistance: float
    stiffness_right: float
    stiffness_left: float
    friction: float
    irregularity: float
    grip_irregularity: float
    turn_resistance: float
    lateral_compliance: float
    soil: bool
    compaction_right: float
    compaction_left: float
    sand_inertia_right: float
    sand_inertia_left: float
    soil_limit_right: float
    soil_limit_left: float
    slips_right: Floats
    forces_right: Floats
    slips_left: Floats
    forces_left: Floats


class Plant:
    """Integrates the robot's true motion on one floor.

    Parameters
    ----------
    physics : RobotPhysics
        The real robot.
    surface : Surface or ZonedSurface
        The floor (a banded floor changes surface along x).
    floor : FloorField or None
        The floor's irregularities; None for a perfectly uniform floor.
    start : Pose
        True start pose.
    step : float
        Integration step, in s.
    """

    def __init__(
        self,
        physics: RobotPhysics,
        surface: Floor,
        floor: FloorField | None,
        start: Pose,
        step: float = 0.005,
    ) -> None:
        if not (step > 0.0 and math.isfinite(step)):
            raise ValueError(f"step must be > 0, got {step!r} s")
        self.physics = physics
        self.surface = surface
        self._step = step
        self._loads = physics.wheel_loads()
        self._geometry_cache: dict[int, tuple[float, float, float]] = {}
        self._soil_cache: dict[int, tuple[SoilContact, SoilContact] | None] = {}
        self._params_cache: dict[tuple[Surface, float], KinematicParams] = {}  # `effective_params`
        mass = physics.geometry.mass
        self._chassis = Chassis(
            self._loads[0],
            self._loads[1],
            0.5 * mass,
            physics.motor_time_constant,
            physics.max_wheel_acceleration,
            physics.com_offset,
            self._loads[0] / mass,
            self._loads[1] / mass,
        )
        self._surfaces = surface.surfaces if isinstance(surface, ZonedSurface) else (surface,)
        self._band = surface.band if isinstance(surface, ZonedSurface) else math.inf
        self._grounds = tuple(self.ground(s) for s in self._surfaces)
        self._waves = () if floor is None else floor.waves
        self._wave_scale = 0.0 if floor is None else floor.scale
        self._quantum = physics.count_quantum  # rad/s per count/s
        self._state = PlantState(
            start.x, start.y, start.theta, 0.0, 0.0, 0.0, 0.0, 0.0, _GRIPPING, _GRIPPING, SKID_AT_REST
        )
        self.time = 0.0
        self._times, self._xs, self._ys, self._thetas = [0.0], [start.x], [start.y], [start.theta]

    @classmethod
    def prepare(cls) -> None:
        """Make ready in this process what every plant of this class runs on (nothing, in Python)."""

    def surface_at(self, x: float, y: float) -> Surface:
        """The surface under the point (x, y), in m."""
        return self._surfaces[band_index(x, self._band, len(self._surfaces))]

    def wheel_geometry(self, surface: Surface) -> tuple[float, float, float]:
        """Loaded radii (right, left) and effective wheelbase on `surface`, in m."""
        key = id(surface)
        cached = self._geometry_cache.get(key)
        if cached is None:
            g, p = self.physics.geometry, self.physics
            load_right, load_left = self._loads
            cached = (
                g.wheel_radius_right * (1.0 + p.radius_error_right)
                - load_right / surface.compression_stiffness,
                g.wheel_radius_left * (1.0 + p.radius_error_left) - load_left / surface.compression_stiffness,
                g.wheelbase * (1.0 + p.wheelbase_error) * (1.0 + surface.contact_spread),
            )
            self._geometry_cache[key] = cached
        return cached

    def soil_contacts(self, surface: Surface) -> tuple[SoilContact, SoilContact] | None:
        """The drive wheels' contacts (right, left) with `surface`'s soil under their static loads."""
        key = id(surface)
        if key not in self._soil_cache:
            soil, p = surface.soil, self.physics
            diameter = 2.0 * p.geometry.wheel_radius_right
            self._soil_cache[key] = (
                None
                if soil is None
                else (
                    SoilContact(soil, diameter, p.wheel_width, self._loads[0]),
                    SoilContact(soil, diameter, p.wheel_width, self._loads[1]),
                )
            )
        return self._soil_cache[key]

    def ground(self, surface: Surface) -> Ground:
        """`surface` as this robot's wheels meet it: the constants `advance` needs there."""
        rho_r, rho_l, b_e = self.wheel_geometry(surface)
        stiff_r, stiff_l = _stiffnesses(surface)
        soil = self.soil_contacts(surface)
        right, left = (_NO_SOIL, _NO_SOIL) if soil is None else (_soil_terms(soil[0]), _soil_terms(soil[1]))
        return Ground(
            rho_r,
            rho_l,
            b_e,
            surface.rolling_resistance,
            stiff_r,
            stiff_l,
            surface.friction,
            surface.irregularity,
            surface.grip_irregularity,
            surface.turn_resistance,
            surface.lateral_compliance,
            soil is not None,
            right[0],
            left[0],
            right[1],
            left[1],
            right[2],
            left[2],
            right[3],
            right[4],
            left[3],
            left[4],
        )

    def static_resistance(self, surface: Surface) -> float:
        """The rolling-resistance coefficient of `surface` for this robot at rest: the tyres' own and,
        on a soil, the compaction resistance of both wheels' sinkage (Bekker, eq. T.4), load-weighted."""
        soil = self.soil_contacts(surface)
        if soil is None:
            return surface.rolling_resistance
        right, left = self._loads
        return surface.rolling_resistance + (right * soil[0].compaction + left * soil[1].compaction) / (
            right + left
        )

    def steady_slips(self, surface: Surface, demand: float, speed: float = 0.0) -> tuple[float, float]:
        """The slips (right, left) that pass a steady force per unit load `demand` on `surface` (on a
        soil, its compaction resistance added, and the bulldozed sand's at the wheels' ground speed
        `speed`, m/s); the largest slip where none passes it."""
        stiff_r, stiff_l = _stiffnesses(surface)
        soil = self.soil_contacts(surface)
        if soil is None:
            slips = (
                dugoff_slip(demand, stiff_r, surface.friction),
                dugoff_slip(demand, stiff_l, surface.friction),
            )
        else:
            slips = tuple(c.slip(demand + c.compaction + c.bulldozing(speed)) for c in soil)  # type: ignore[assignment]
        right, left = (1.0 if math.isnan(s) else s for s in slips)
        return right, left

    def effective_params(self, surface: Surface, speed: float = 0.0) -> KinematicParams:
        """The kinematic parameters this robot shows on `surface` in steady motion.

        alpha, beta from straight driving, gamma, psi from turning on the
        spot (the four-parameter model cannot hold both exactly): loaded
        radii, steady slip from rolling resistance (and turn scrub in turns),
        effective wheelbase; the floor's irregularities average out and
        acceleration transients are left aside. `speed` is the wheels' ground
        speed, in m/s (only sand's bulldozing depends on it; the records'
        truth is at 0, the slow limit).
        """
        key = (surface, speed)
        known = self._params_cache.get(key)
        if known is None:
            if len(self._params_cache) >= _PARAMS_KEPT:
                self._params_cache.clear()
            known = self._params_cache[key] = self._effective_params(surface, speed)
        return known

    def _effective_params(self, surface: Surface, speed: float) -> KinematicParams:
        rho_r, rho_l, b_e = self.wheel_geometry(surface)
        g = self.physics.geometry
        c, k = surface.rolling_resistance, surface.turn_resistance
        straight_r, straight_l = self.steady_slips(surface, c, speed)
        turn_r, turn_l = self.steady_slips(surface, c + k, speed)
        turning = g.wheelbase / b_e
        return KinematicParams(
            alpha=rho_r * (1.0 - straight_r) / g.wheel_radius_right,
            beta=rho_l * (1.0 - straight_l) / g.wheel_radius_left,
            gamma=rho_r * (1.0 - turn_r) / g.wheel_radius_right * turning,
            psi=rho_l * (1.0 - turn_l) / g.wheel_radius_left * turning,
        )

    @property
    def state(self) -> PlantState:
        """The state now."""
        return self._state

    @property
    def loaded_radii(self) -> tuple[float, float]:
        """Loaded radii (right, left) of the wheels where the robot stands, in m."""
        state = self._state
        right, left, _ = self.wheel_geometry(self.surface_at(state.x, state.y))
        return right, left

    @property
    def effective_wheelbase(self) -> float:
        """Effective wheelbase where the robot stands, in m."""
        state = self._state
        return self.wheel_geometry(self.surface_at(state.x, state.y))[2]

    @property
    def pose(self) -> Pose:
        """The true pose now."""
        state = self._state
        return Pose(state.x, state.y, state.theta)

    @property
    def wheel_rotation(self) -> tuple[float, float]:
        """(right, left) rotation of the wheels since the start, in rad (not the ground's distance)."""
        state = self._state
        return state.turned_right, state.turned_left

    @property
    def ground_speed(self) -> float:
        """The drive wheels' mean ground speed now, |v_R| and |v_L| averaged, in m/s."""
        state = self._state
        return 0.5 * (abs(state.right.ground_speed) + abs(state.left.ground_speed))

    @property
    def wheel_speeds(self) -> WheelSpeeds:
        """The true wheel speeds now, in rad/s."""
        state = self._state
        return WheelSpeeds(state.w_right, state.w_left)

    @property
    def at_rest(self) -> bool:
        """True when both wheels are stopped and neither they nor the body slide (on ice, the robot
        may coast)."""
        return is_at_rest(self._state)

    def quantise(self, wheels: WheelSpeeds) -> WheelSpeeds:
        """The speeds the motor board really runs: whole encoder counts per second, at most the top speed."""
        q, top = self._quantum, self.physics.geometry.max_wheel_speed
        return WheelSpeeds(quantised(wheels.right, q, top), quantised(wheels.left, q, top))

    def hold(self, wheels: WheelSpeeds, duration: float) -> None:
        """Command `wheels` (rad/s) for `duration` s (the board's timer resolution)."""
        target = self.quantise(wheels)
        self._drive(target.right, target.left, ticks(duration, self.physics.timer_resolution))

    def hold_slices(self, slices: Sequence[tuple[float, float, float]]) -> None:
        """`hold` each (right, left in rad/s, duration in s) of `slices` in turn."""
        for right, left, duration in slices:
            self.hold(WheelSpeeds(right, left), duration)

    def hold_dithered(self, dither: DitherState, tick_count: int, per_slice: int) -> None:
        """Hold both wheels' dithered speeds for `tick_count` timer ticks in slices of `per_slice` ticks:
        `hold_slices` of `rlsdrive.dither.dither_slices`, which carries `dither` on in place."""
        slices = dither_slices(dither, tick_count, per_slice, self._quantum, self.physics.timer_resolution)
        self.hold_slices(slices.tolist())

    def step(self, wheels: WheelSpeeds, dt: float) -> None:
        """Integrate `dt` s (any length, in steps of at most `step`) with the wheels commanded as given.

        For a plant driven in real time by a fake device; `wheels` is used as
        the board's command (no quantisation here: the device sends counts).
        """
        self._drive(wheels.right, wheels.left, dt)

    def stop(self) -> None:
        """Command zero and integrate until both wheels are at rest."""
        elapsed = 0.0
        while not self.at_rest:
            self._advance(0.0, 0.0, self._step)
            elapsed += self._step
            if elapsed > MAX_SETTLE:
                raise RuntimeError(f"the simulated wheels did not stop within {MAX_SETTLE:g} s")

    def wait(self, duration: float) -> None:
        """Let time pass with the robot at rest."""
        if not self.at_rest:
            raise RuntimeError("wait() needs the robot at rest; call stop() first")
        self.time += duration
        self._log()

    def place(self, pose: Pose) -> None:
        """Put the (stopped) robot at `pose`, as an operator would."""
        if not self.at_rest:
            raise RuntimeError("place() needs the robot at rest; call stop() first")
        self._state = self._state._replace(x=pose.x, y=pose.y, theta=pose.theta)
        self._log()

    @property
    def times(self) -> Sequence[float]:
        """The log's times since the start, in s: after every step, wait and placement."""
        return self._column(0)

    @property
    def xs(self) -> Sequence[float]:
        """The true x at each of `times`, in m."""
        return self._column(1)

    @property
    def ys(self) -> Sequence[float]:
        """The true y at each of `times`, in m."""
        return self._column(2)

    @property
    def thetas(self) -> Sequence[float]:
        """The true heading at each of `times`, in rad."""
        return self._column(3)

    def pose_at(self, t: float) -> Pose:
        """True pose at time `t` (s) from the log, linearly interpolated."""
        i = self._logged_until(t)
        if i == 0:
            return Pose(*self._entry(0)[1:])
        if i >= self._logged():
            return self.pose
        t0, x0, y0, th0 = self._entry(i - 1)
        t1, x1, y1, th1 = self._entry(i)
        a = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
        return Pose(x0 + a * (x1 - x0), y0 + a * (y1 - y0), th0 + a * angle_diff(th1, th0))

    def _logged(self) -> int:
        """How many entries the log holds."""
        return len(self._times)

    def _logged_until(self, t: float) -> int:
        """How many of the log's entries are at or before `t` (s)."""
        return bisect_right(self._times, t)

    def _entry(self, i: int) -> tuple[float, float, float, float]:
        """The log's entry `i`: time (s), x, y (m), theta (rad)."""
        return self._times[i], self._xs[i], self._ys[i], self._thetas[i]

    def _column(self, index: int) -> Sequence[float]:
        """One of the log's columns (time, x, y, theta), as a list."""
        return (self._times, self._xs, self._ys, self._thetas)[index]

    def _log(self) -> None:
        state = self._state
        self._times.append(self.time)
        self._xs.append(state.x)
        self._ys.append(state.y)
        self._thetas.append(state.theta)

    def _drive(self, command_right: float, command_left: float, duration: float) -> None:
        """Integrate `duration` s with the board commanded as given, in steps of at most `step`."""
        remaining = duration
        while remaining > 1e-12:
            dt = min(self._step, remaining)
            self._advance(command_right, command_left, dt)
            remaining -= dt

    def _advance(self, command_right: float, command_left: float, dt: float) -> None:
        state = self._state
        self._state = advance(
            state,
            self._chassis,
            self._grounds[band_index(state.x, self._band, len(self._grounds))],
            self._waves,
            self._wave_scale,
            command_right,
            command_left,
            dt,
        )
        self.time += dt
        self._log()


_PARAMS_KEPT = 256
"""`Plant.effective_params` answers kept (a robot asks at rest, and on the move at many speeds)."""


def quantised(speed: float, quantum: float, top: float) -> float:
    """`speed` (rad/s) in whole `quantum`s (one encoder count per second), within +/- `top`."""
    if abs(speed) > 2.0 * top:  # clipped either way; first, so that the count fits 64 bits compiled
        speed = math.copysign(2.0 * top, speed)
    return max(-top, min(top, round(speed / quantum) * quantum))


def ticks(duration: float, tick: float) -> float:
    """`duration` (s) in whole timer ticks of `tick` s, at least one."""
    return max(round(duration / tick), 1) * tick


def is_at_rest(state: PlantState) -> bool:
    """Both wheels stopped and neither they nor the body sliding."""
    return (
        state.skid.velocity == 0.0
        and state.w_right == 0.0
        and state.w_left == 0.0
        and state.right.ground_speed == 0.0
        and state.left.ground_speed == 0.0
    )


def motor_step(speed: float, command: float, dt: float, tau: float, limit: float, decay: float) -> float:
    """A wheel's speed (rad/s) `dt` s on, tracking `command` with the lag `tau` (s), its rate clipped
    at `limit` (rad/s^2); `decay` is exp(-dt / tau), which the step computes once for both wheels."""
    error = command - speed
    if abs(error) > limit * tau:
        # Rate-limited: ramp at the acceleration limit without passing the lag's knee.
        ramp = limit * dt
        knee = error - math.copysign(limit * tau, error)
        if abs(knee) >= ramp:
            return speed + math.copysign(ramp, error)
        used = abs(knee) / limit
        speed += knee
        dt -= used
        error = command - speed
        decay = math.exp(-dt / tau)  # over what is left of the step
    # First-order lag, integrated exactly.
    speed = command - error * decay
    if command == 0.0 and abs(speed) < _SETTLED:
        speed = 0.0
    return speed


def advance(
    state: PlantState,
    chassis: Chassis,
    ground: Ground,
    waves: Rows,
    wave_scale: float,
    command_right: float,
    command_left: float,
    dt: float,
) -> PlantState:
    """The state `dt` s on, the board commanded as given (rad/s), on `ground` (the surface under the
    robot at the step's start) with the floor's irregularities `waves` (`FloorField`; none: uniform)."""
    rho_r, rho_l, b_e = ground.rho_right, ground.rho_left, ground.wheelbase
    n_r, n_l = chassis.load_right, chassis.load_left
    half_mass = chassis.half_mass
    x, y, theta = state.x, state.y, state.theta
    contact_r, contact_l, skid = state.right, state.left, state.skid

    w_r0, w_l0 = state.w_right, state.w_left
    tau, limit = chassis.time_constant, chassis.max_acceleration
    decay = math.exp(-dt / tau)
    w_r1 = motor_step(w_r0, command_right, dt, tau, limit, decay)
    w_l1 = motor_step(w_l0, command_left, dt, tau, limit, decay)
    # Wheel rotation (what an encoder counts), whatever the ground does.
    turned_r = state.turned_right + 0.5 * (w_r0 + w_r1) * dt
    turned_l = state.turned_left + 0.5 * (w_l0 + w_l1) * dt
    # Mean rim speeds over the step and rim accelerations.
    u_r = 0.5 * rho_r * (w_r0 + w_r1)
    u_l = 0.5 * rho_l * (w_l0 + w_l1)
    a_r = rho_r * (w_r1 - w_r0) / dt
    a_l = rho_l * (w_l1 - w_l0) / dt

    # Floor under each wheel.
    c_rr_r = c_rr_l = ground.rolling_resistance
    stiff_r, stiff_l = ground.stiffness_right, ground.stiffness_left
    grip_r = grip_l = 1.0
    sin_t, cos_t = math.sin(theta), math.cos(theta)  # the wheels' contacts, and the arc
    if len(waves) > 0:
        half = 0.5 * b_e
        f_r = wave_sum(waves, wave_scale, x + half * sin_t, y - half * cos_t)
        f_l = wave_sum(waves, wave_scale, x - half * sin_t, y + half * cos_t)
        rough_r = max(0.0, 1.0 + ground.irregularity * f_r)
        rough_l = max(0.0, 1.0 + ground.irregularity * f_l)
        grip_r = max(0.2, 1.0 - ground.grip_irregularity * f_r)
        grip_l = max(0.2, 1.0 - ground.grip_irregularity * f_l)
    else:
        rough_r = rough_l = 1.0
    if ground.soil:  # the sinkage's compaction (Bekker, eq. T.4) and the sand's inertia (T.6)
        c_rr_r += ground.compaction_right + bulldozing(ground.sand_inertia_right, contact_r.ground_speed, n_r)
        c_rr_l += ground.compaction_left + bulldozing(ground.sand_inertia_left, contact_l.ground_speed, n_l)
    c_rr_r *= rough_r
    c_rr_l *= rough_l

    # Force per unit load each wheel must transmit: resistance, and its share's inertia.
    scrub = ground.turn_resistance * math.tanh((u_r - u_l) / b_e / _TURN_RATE_SCALE)
    resist_r = _sign(u_r) * c_rr_r + scrub
    resist_l = _sign(u_l) * c_rr_l - scrub
    carried = state.yaw_rate * skid.velocity  # the side slip turned forward: w v_y
    inertia_r = half_mass * (a_r - carried) / n_r
    inertia_l = half_mass * (a_l - carried) / n_l
    # A sliding contact's friction is against its slip velocity (Coulomb): its forward and
    # sideways shares of the limit from the last step's slip; a gripping one's side force is
    # what the friction circle leaves after its forward force.
    split_r, ahead_r, aside_r = _sliding_split(u_r, contact_r, skid)
    split_l, ahead_l, aside_l = _sliding_split(u_l, contact_l, skid)
    demand_r, demand_l = resist_r + inertia_r, resist_l + inertia_l
    if not ground.soil:  # Dugoff's tyre, friction-limited (eq. T.2), on the forward share of mu
        limit_r, limit_l = ground.friction * grip_r, ground.friction * grip_l
        slip_r = dugoff_slip(demand_r, stiff_r * grip_r, limit_r * ahead_r)
        slip_l = dugoff_slip(demand_l, stiff_l * grip_l, limit_l * ahead_l)
    else:  # the soil's shear traction (eq. T.5), its strength varying as the grip (and the share)
        limit_r, limit_l = ground.soil_limit_right * grip_r, ground.soil_limit_left * grip_l
        slip_r = (
            math.nan
            if ahead_r < _NO_SHARE
            else table_slip(ground.slips_right, ground.forces_right, demand_r / (grip_r * ahead_r))
        )
        slip_l = (
            math.nan
            if ahead_l < _NO_SHARE
            else table_slip(ground.slips_left, ground.forces_left, demand_l / (grip_l * ahead_l))
        )
    contact_r = wheel_step(
        u_r, contact_r, resist_r, inertia_r, limit_r * ahead_r, slip_r, n_r / half_mass, dt, carried
    )
    contact_l = wheel_step(
        u_l, contact_l, resist_l, inertia_l, limit_l * ahead_l, slip_l, n_l / half_mass, dt, carried
    )
    v_r, v_l = contact_r.ground_speed, contact_l.ground_speed

    linear = 0.5 * (v_r + v_l)
    yaw_rate = (v_r - v_l) / b_e
    yaw_accel = (yaw_rate - state.yaw_rate) / dt
    # Lateral skid from the lateral acceleration at the axle (eq. T.7), on what friction leaves.
    capacity = chassis.side_share_right * _side_limit(
        limit_r, contact_r, split_r, aside_r
    ) + chassis.side_share_left * _side_limit(limit_l, contact_l, split_l, aside_l)
    demand = linear * yaw_rate + chassis.com_offset * yaw_accel
    skid = skid_step(skid, demand, ground.lateral_compliance, capacity, dt)
    lateral = skid.velocity

    # Exact arc for the forward motion, lateral skid along the mid heading.
    turn = yaw_rate * dt
    mid = theta + 0.5 * turn
    dx, dy = arc_from_heading(theta, sin_t, cos_t, linear, yaw_rate, dt)
    dx -= lateral * dt * math.sin(mid)
    dy += lateral * dt * math.cos(mid)
    return PlantState(
        x + dx,
        y + dy,
        wrap_angle(theta + turn),
        w_r1,
        w_l1,
        turned_r,
        turned_l,
        yaw_rate,
        contact_r,
        contact_l,
        skid,
    )


def _sliding_split(rim: float, contact: WheelState, skid: SkidState) -> tuple[bool, float, float]:
    """Whether a contact slides, and its friction's (forward, sideways) shares if it does: its slip
    velocity's direction cosines (rim - ground speed, side slip); (False, 1, 0) while it grips
    lengthwise."""
    if not contact.sliding:  # gripping lengthwise: the friction circle applies, whatever the skid does
        return False, 1.0, 0.0
    forward, sideways = rim - contact.ground_speed, skid.velocity
    # Not math.hypot: CPython's and C's (numba's) differ in the last bit now and then, which a closed
    # loop on a sliding floor amplifies into another run; the square root is correctly rounded in both.
    norm = math.sqrt(forward * forward + sideways * sideways)
    if norm < _SLIP_FLOOR:
        return False, 1.0, 0.0
    return True, abs(forward) / norm, abs(sideways) / norm


def _side_limit(limit: float, contact: WheelState, split: bool, sideways: float) -> float:
    """The side force per unit load a contact can give: its sideways share if it slides (`split`),
    else the friction circle's remainder after its forward force."""
    if split:
        return limit * sideways
    return math.sqrt(max(0.0, limit * limit - contact.force * contact.force))


def _stiffnesses(surface: Surface) -> tuple[float, float]:
    """The tyres' slip stiffnesses (right, left) on `surface`: C_s (1 - a) and C_s (1 + a)."""
    return surface.slip_stiffness * (1.0 - surface.tyre_asymmetry), surface.slip_stiffness * (
        1.0 + surface.tyre_asymmetry
    )


def _soil_terms(contact: SoilContact) -> tuple[float, float, float, list[float], list[float]]:
    """A soil contact's compaction, sand inertia, traction limit and slip table, for `Ground`."""
    slips, forces = contact.table
    return contact.compaction, contact.sand_inertia, contact.limit, slips, forces


_NO_SOIL: tuple[float, float, float, list[float], list[float]] = (0.0, 0.0, 0.0, [0.0], [0.0])


def _sign(value: float) -> float:
    if value > 1e-9:
        return 1.0
    if value < -1e-9:
        return -1.0
    return 0.0
