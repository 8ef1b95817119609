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
   (Bekker) and the bulldozed sand's inertia R_v(v_i) / N_i (`rlsdrive.sim.tyre`).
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

See `docs/simulation.md` for the derivation and the preset values.
"""

from __future__ import annotations

import math
from bisect import bisect_right

from rlsdrive.angles import angle_diff, wrap_angle
from rlsdrive.datatypes import KinematicParams, Pose, WheelSpeeds
from rlsdrive.kinematics import arc_displacement
from rlsdrive.sim.floor import FloorField
from rlsdrive.sim.models import Floor, RobotPhysics, Surface
from rlsdrive.sim.tyre import (
    SKID_AT_REST,
    SkidState,
    SoilContact,
    WheelState,
    dugoff_slip,
    skid_step,
    wheel_step,
)

__all__ = ["Plant"]

_SETTLED = 0.01  # rad/s: a wheel slower than this after a stop is at rest
_MAX_SETTLE = 5.0  # s: a stop that takes longer than this is a simulator fault
_TURN_RATE_SCALE = 0.2  # rad/s: yaw rate at which the turn scrub is fully developed
_GRIPPING = WheelState(0.0, False, 0.0, 0.0)
_SLIP_FLOOR = 1e-6  # m/s: a slip velocity below this has no direction; the friction circle holds
_NO_SHARE = 1e-9  # a sliding contact whose forward share is below this passes no forward force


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
        self._floor = floor
        self._step = step
        self._loads = physics.wheel_loads()
        self._geometry_cache: dict[int, tuple[float, float, float]] = {}
        self._soil_cache: dict[int, tuple[SoilContact, SoilContact] | None] = {}
        self._contact_right = self._contact_left = _GRIPPING
        self._skid = SKID_AT_REST
        mass = physics.geometry.mass
        self._side_share = (self._loads[0] / mass, self._loads[1] / mass)  # side force per unit mu, m/s^2
        self._quantum = 2.0 * math.pi / physics.encoder_counts  # rad/s per count/s
        self._x, self._y, self._theta = start.x, start.y, start.theta
        self._w_right = 0.0
        self._turned_right = 0.0
        self._turned_left = 0.0
        self._w_left = 0.0
        self._yaw_rate = 0.0
        self.time = 0.0
        self.times: list[float] = [0.0]
        self.xs: list[float] = [start.x]
        self.ys: list[float] = [start.y]
        self.thetas: list[float] = [start.theta]

    def surface_at(self, x: float, y: float) -> Surface:
        """The surface under the point (x, y), in m."""
        floor = self.surface
        return floor if isinstance(floor, Surface) else floor.surface_at(x, y)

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
        right, left = (1.0 if s is None else s for s in slips)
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
    def loaded_radii(self) -> tuple[float, float]:
        """Loaded radii (right, left) of the wheels where the robot stands, in m."""
        right, left, _ = self.wheel_geometry(self.surface_at(self._x, self._y))
        return right, left

    @property
    def effective_wheelbase(self) -> float:
        """Effective wheelbase where the robot stands, in m."""
        return self.wheel_geometry(self.surface_at(self._x, self._y))[2]

    @property
    def pose(self) -> Pose:
        """The true pose now."""
        return Pose(self._x, self._y, self._theta)

    @property
    def wheel_rotation(self) -> tuple[float, float]:
        """(right, left) rotation of the wheels since the start, in rad (not the ground's distance)."""
        return self._turned_right, self._turned_left

    @property
    def ground_speed(self) -> float:
        """The drive wheels' mean ground speed now, |v_R| and |v_L| averaged, in m/s."""
        return 0.5 * (abs(self._contact_right.ground_speed) + abs(self._contact_left.ground_speed))

    @property
    def wheel_speeds(self) -> WheelSpeeds:
        """The true wheel speeds now, in rad/s."""
        return WheelSpeeds(self._w_right, self._w_left)

    @property
    def at_rest(self) -> bool:
        """True when both wheels are stopped and neither they nor the body slide (on ice, the robot
        may coast)."""
        return (
            self._skid.velocity == 0.0
            and self._w_right == 0.0
            and self._w_left == 0.0
            and self._contact_right.ground_speed == 0.0
            and self._contact_left.ground_speed == 0.0
        )

    def quantise(self, wheels: WheelSpeeds) -> WheelSpeeds:
        """The speeds the motor board really runs: whole encoder counts per second, at most the top speed."""
        q = self._quantum
        top = self.physics.geometry.max_wheel_speed
        right = max(-top, min(top, round(wheels.right / q) * q))
        left = max(-top, min(top, round(wheels.left / q) * q))
        return WheelSpeeds(right, left)

    def hold(self, wheels: WheelSpeeds, duration: float) -> None:
        """Command `wheels` (rad/s) for `duration` s (the board's timer resolution)."""
        tick = self.physics.timer_resolution
        remaining = max(round(duration / tick), 1) * tick
        target = self.quantise(wheels)
        while remaining > 1e-12:
            dt = min(self._step, remaining)
            self._advance(target.right, target.left, dt)
            remaining -= dt

    def step(self, wheels: WheelSpeeds, dt: float) -> None:
        """Integrate `dt` s (any length, in steps of at most `step`) with the wheels commanded as given.

        For a plant driven in real time by a fake device; `wheels` is used as
        the board's command (no quantisation here: the device sends counts).
        """
        remaining = dt
        while remaining > 1e-12:
            piece = min(self._step, remaining)
            self._advance(wheels.right, wheels.left, piece)
            remaining -= piece

    def stop(self) -> None:
        """Command zero and integrate until both wheels are at rest."""
        elapsed = 0.0
        while not self.at_rest:
            self._advance(0.0, 0.0, self._step)
            elapsed += self._step
            if elapsed > _MAX_SETTLE:
                raise RuntimeError("the simulated wheels did not stop within 5 s")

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
        self._x, self._y, self._theta = pose.x, pose.y, pose.theta
        self._log()

    def pose_at(self, t: float) -> Pose:
        """True pose at time `t` (s) from the log, linearly interpolated."""
        times = self.times
        i = bisect_right(times, t)
        if i == 0:
            return Pose(self.xs[0], self.ys[0], self.thetas[0])
        if i >= len(times):
            return self.pose
        t0, t1 = times[i - 1], times[i]
        a = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
        th0, th1 = self.thetas[i - 1], self.thetas[i]
        dth = angle_diff(th1, th0)
        return Pose(
            self.xs[i - 1] + a * (self.xs[i] - self.xs[i - 1]),
            self.ys[i - 1] + a * (self.ys[i] - self.ys[i - 1]),
            th0 + a * dth,
        )

    def _log(self) -> None:
        self.times.append(self.time)
        self.xs.append(self._x)
        self.ys.append(self._y)
        self.thetas.append(self._theta)

    def _motor(self, speed: float, command: float, dt: float) -> float:
        tau = self.physics.motor_time_constant
        limit = self.physics.max_wheel_acceleration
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
        # First-order lag, integrated exactly.
        speed = command - error * math.exp(-dt / tau)
        if command == 0.0 and abs(speed) < _SETTLED:
            speed = 0.0
        return speed

    def _advance(self, command_right: float, command_left: float, dt: float) -> None:
        s = self.surface_at(self._x, self._y)
        rho_r, rho_l, b_e = self.wheel_geometry(s)
        n_r, n_l = self._loads
        half_mass = 0.5 * self.physics.geometry.mass

        w_r0, w_l0 = self._w_right, self._w_left
        w_r1 = self._motor(w_r0, command_right, dt)
        w_l1 = self._motor(w_l0, command_left, dt)
        self._w_right, self._w_left = w_r1, w_l1
        # Wheel rotation (what an encoder counts), whatever the ground does.
        self._turned_right += 0.5 * (w_r0 + w_r1) * dt
        self._turned_left += 0.5 * (w_l0 + w_l1) * dt
        # Mean rim speeds over the step and rim accelerations.
        u_r = 0.5 * rho_r * (w_r0 + w_r1)
        u_l = 0.5 * rho_l * (w_l0 + w_l1)
        a_r = rho_r * (w_r1 - w_r0) / dt
        a_l = rho_l * (w_l1 - w_l0) / dt

        # Floor under each wheel.
        c_rr_r = c_rr_l = s.rolling_resistance
        stiff_r, stiff_l = _stiffnesses(s)
        grip_r = grip_l = 1.0
        if self._floor is not None:
            half = 0.5 * b_e
            sin_t, cos_t = math.sin(self._theta), math.cos(self._theta)
            f_r = self._floor(self._x + half * sin_t, self._y - half * cos_t)
            f_l = self._floor(self._x - half * sin_t, self._y + half * cos_t)
            rough_r = max(0.0, 1.0 + s.irregularity * f_r)
            rough_l = max(0.0, 1.0 + s.irregularity * f_l)
            grip_r = max(0.2, 1.0 - s.grip_irregularity * f_r)
            grip_l = max(0.2, 1.0 - s.grip_irregularity * f_l)
        else:
            rough_r = rough_l = 1.0
        soil = None if s.soil is None else self.soil_contacts(s)
        if soil is not None:  # the sinkage's compaction (Bekker, eq. T.4) and the sand's inertia (T.6)
            c_rr_r += soil[0].compaction + soil[0].bulldozing(self._contact_right.ground_speed)
            c_rr_l += soil[1].compaction + soil[1].bulldozing(self._contact_left.ground_speed)
        c_rr_r *= rough_r
        c_rr_l *= rough_l

        # Force per unit load each wheel must transmit: resistance, and its share's inertia.
        scrub = s.turn_resistance * math.tanh((u_r - u_l) / b_e / _TURN_RATE_SCALE)
        resist_r = _sign(u_r) * c_rr_r + scrub
        resist_l = _sign(u_l) * c_rr_l - scrub
        carried = self._yaw_rate * self._skid.velocity  # the side slip turned forward: w v_y
        inertia_r = half_mass * (a_r - carried) / n_r
        inertia_l = half_mass * (a_l - carried) / n_l
        # A sliding contact's friction is against its slip velocity (Coulomb): its forward and
        # sideways shares of the limit from the last step's slip; a gripping one's side force is
        # what the friction circle leaves after its forward force.
        split_r = _sliding_split(u_r, self._contact_right, self._skid)
        split_l = _sliding_split(u_l, self._contact_left, self._skid)
        ahead_r = 1.0 if split_r is None else split_r[0]
        ahead_l = 1.0 if split_l is None else split_l[0]
        demand_r, demand_l = resist_r + inertia_r, resist_l + inertia_l
        if soil is None:  # Dugoff's tyre, friction-limited (eq. T.2), on the forward share of mu
            limit_r, limit_l = s.friction * grip_r, s.friction * grip_l
            slip_r = dugoff_slip(demand_r, stiff_r * grip_r, limit_r * ahead_r)
            slip_l = dugoff_slip(demand_l, stiff_l * grip_l, limit_l * ahead_l)
        else:  # the soil's shear traction (eq. T.5), its strength varying as the grip (and the share)
            limit_r, limit_l = soil[0].limit * grip_r, soil[1].limit * grip_l
            slip_r = None if ahead_r < _NO_SHARE else soil[0].slip(demand_r / (grip_r * ahead_r))
            slip_l = None if ahead_l < _NO_SHARE else soil[1].slip(demand_l / (grip_l * ahead_l))
        self._contact_right = wheel_step(
            u_r,
            self._contact_right,
            resist_r,
            inertia_r,
            limit_r * ahead_r,
            slip_r,
            n_r / half_mass,
            dt,
            carried,
        )
        self._contact_left = wheel_step(
            u_l,
            self._contact_left,
            resist_l,
            inertia_l,
            limit_l * ahead_l,
            slip_l,
            n_l / half_mass,
            dt,
            carried,
        )
        v_r, v_l = self._contact_right.ground_speed, self._contact_left.ground_speed

        linear = 0.5 * (v_r + v_l)
        yaw_rate = (v_r - v_l) / b_e
        yaw_accel = (yaw_rate - self._yaw_rate) / dt
        self._yaw_rate = yaw_rate
        # Lateral skid from the lateral acceleration at the axle (eq. T.7), on what friction leaves.
        side_r, side_l = self._side_share
        capacity = side_r * _side_limit(limit_r, self._contact_right, split_r) + side_l * _side_limit(
            limit_l, self._contact_left, split_l
        )
        demand = linear * yaw_rate + self.physics.com_offset * yaw_accel
        self._skid = skid_step(self._skid, demand, s.lateral_compliance, capacity, dt)
        lateral = self._skid.velocity

        # Exact arc for the forward motion, lateral skid along the mid heading.
        turn = yaw_rate * dt
        theta = self._theta
        mid = theta + 0.5 * turn
        dx, dy = arc_displacement(theta, linear, yaw_rate, dt)
        dx -= lateral * dt * math.sin(mid)
        dy += lateral * dt * math.cos(mid)
        self._x += dx
        self._y += dy
        self._theta = wrap_angle(theta + turn)
        self.time += dt
        self._log()


def _sliding_split(rim: float, contact: WheelState, skid: SkidState) -> tuple[float, float] | None:
    """(forward, sideways) shares of a sliding contact's friction: its slip velocity's direction
    cosines (rim - ground speed, side slip); None while it grips lengthwise."""
    if not contact.sliding:  # gripping lengthwise: the friction circle applies, whatever the skid does
        return None
    forward, sideways = rim - contact.ground_speed, skid.velocity
    norm = math.hypot(forward, sideways)
    if norm < _SLIP_FLOOR:
        return None
    return abs(forward) / norm, abs(sideways) / norm


def _side_limit(limit: float, contact: WheelState, split: tuple[float, float] | None) -> float:
    """The side force per unit load a contact can give: its share if it slides, else the friction
    circle's remainder after its forward force."""
    if split is not None:
        return limit * split[1]
    return math.sqrt(max(0.0, limit * limit - contact.force * contact.force))


def _stiffnesses(surface: Surface) -> tuple[float, float]:
    """The tyres' slip stiffnesses (right, left) on `surface`: C_s (1 - a) and C_s (1 + a)."""
    return surface.slip_stiffness * (1.0 - surface.tyre_asymmetry), surface.slip_stiffness * (
        1.0 + surface.tyre_asymmetry
    )


def _sign(value: float) -> float:
    if value > 1e-9:
        return 1.0
    if value < -1e-9:
        return -1.0
    return 0.0
