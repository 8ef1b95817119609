"""Friction-limited tyres on a rigid floor: the force a wheel can pass to it, and the lateral skid.

A slip curve monotone in the slip ratio s = (u - v) / |u| (u the rim speed,
v the ground speed; s > 0 drives, s < 0 brakes), bounded (a soil's is in
`rlsdrive.sim.soil`; `wheel_step` takes either's inverse):

`dugoff_force`, `dugoff_slip` — a rubber tyre on a rigid floor (Dugoff, Fancher & Segel,
"An analysis of tire traction properties and their influence on vehicle
dynamic performance", SAE 700377, 1970), longitudinal only. With C the slip
stiffness per unit load and mu the floor's friction coefficient::

    F / N = C s / (1 - |s|) f(lam),  lam = mu (1 - |s|) / (2 C |s|),        (T.1)
    f = 1 for lam >= 1 (linear), (2 - lam) lam below (saturating)

so F / N is linear up to mu / 2 and tends to mu at full slip. Its inverse,
the slip that passes a force demand f = F / N, is closed-form::

    s = f / (C + |f|)                          for |f| <= mu / 2            (T.2)
    s = sgn(f) mu^2 / (4 C (mu - |f|) + mu^2)  for mu / 2 < |f| < mu

and no slip passes |f| >= mu: the wheel spins (or locks) and slides. The
inverses here return nan where no slip passes the demand (a float, not
None: numba compiles this code, `rlsdrive.sim.compiled`).

`skid_slip`, `skid_step` — the lateral skid. The body's lateral slip
velocity v at the axle against the lateral acceleration a the tyres must
give it (centripetal and yaw start-up, a = V w + d dw/dt), with a lateral
compliance k (s) and the tyres' lateral capacity A (m/s^2), Dugoff's shape
again, in slip velocity (its linear part is the thesis's plant, v = -k a)::

    a = -v / k                              for |v| <= k A / 2              (T.7)
    a = -sgn(v) (A - A^2 k / (4 |v|))       beyond, tending to A

The capacity is what friction leaves after the wheels' driving forces (the
friction circle, per wheel: A_i = g_i sqrt(mu_i^2 - f_i^2), g_i = N_i / m
scaled by the drive wheels' share of the weight; the caster swivels and
carries no side force). Beyond it the robot slides sideways:
dv/dt = -sgn(v) A - a, until v meets the gripping solution again.
"""

from __future__ import annotations

import math
from typing import NamedTuple

__all__ = [
    "MAX_SLIP",
    "SKID_AT_REST",
    "SkidState",
    "WheelState",
    "dugoff_force",
    "dugoff_slip",
    "skid_force",
    "skid_slip",
    "skid_step",
    "wheel_step",
]

MAX_SLIP = 0.999
"""|s| at most: a wheel turning with the ground still (s = 1) is sliding, handled as such."""


def dugoff_force(slip: float, stiffness: float, friction: float) -> float:
    """Dugoff's F / N at slip ratio `slip`, slip stiffness C and friction mu (eq. T.1)."""
    s = max(-MAX_SLIP, min(MAX_SLIP, slip))
    if s == 0.0:
        return 0.0
    lam = friction * (1.0 - abs(s)) / (2.0 * stiffness * abs(s))
    shape = 1.0 if lam >= 1.0 else (2.0 - lam) * lam
    return stiffness * s / (1.0 - abs(s)) * shape


def dugoff_slip(demand: float, stiffness: float, friction: float) -> float:
    """Return the slip ratio passing `demand` = F / N on Dugoff's curve (eq. T.2); nan at or beyond mu."""
    f, mu = abs(demand), friction
    if f >= mu:
        return math.nan
    s = f / (stiffness + f) if f <= 0.5 * mu else mu * mu / (4.0 * stiffness * (mu - f) + mu * mu)
    return math.copysign(s, demand)


class WheelState(NamedTuple):
    """One wheel's contact after a step: ground speed (m/s), whether it slides, the force per unit
    load it passed to the floor, and its slip ratio. (A named tuple: the plant makes two a step.)"""

    ground_speed: float
    sliding: bool
    force: float
    slip: float


def wheel_step(
    rim: float,
    previous: WheelState,
    resistance: float,
    inertia: float,
    limit: float,
    slip_for: float,
    accel_per_force: float,
    dt: float,
    carried: float = 0.0,
) -> WheelState:
    """Where one wheel's contact point goes over `dt` s.

    Parameters
    ----------
    rim : float
        The rim speed u over the step, in m/s.
    previous : WheelState
        The contact after the previous step.
    resistance : float
        The resisting force per unit load (rolling, compaction, turn scrub), signed against motion.
    inertia : float
        The force per unit load the robot's share needs to follow the rim's acceleration.
    limit : float
        The contact's largest force per unit load (mu, or the soil's traction at full slip).
    slip_for : float
        The slip that passes resistance + inertia (the curve's inverse), nan if beyond the limit.
    accel_per_force : float
        Ground acceleration per unit of force per load: N / (m / 2), in m/s^2.
    dt : float
        The step, in s.
    carried : float
        The body's rotation turning its side slip into the wheel's direction, w v_y, in m/s^2 (the
        robot's share needs `inertia` less this; sliding, the ground speed gains it).

    Gripping, the ground speed is u - s |u| (the quasi-static tyre: the thesis's plant). Beyond the
    limit, while sliding, or where the gripping solution is farther than friction can move the
    ground in one step (near the curve's flat top, where a small change of force moves the slip
    far), the contact passes +/- `limit` against the slip and the ground speed follows the robot's
    dynamics, (m / 2) (dv/dt - w v_y) = N (F - resistance), until it has caught up with the gripping
    solution. The contact never gives energy: F (u - v) >= 0.
    """
    demand = resistance + inertia
    v = previous.ground_speed
    grips = not math.isnan(slip_for)  # some slip passes the demand
    target = rim - slip_for * abs(rim)  # the gripping solution (nan if none)
    # The ground's speed is continuous: friction and resistance together change it by at most `reach`.
    reach = dt * (accel_per_force * (limit + abs(resistance)) + abs(carried))
    # Grips if it did, or if the ground is between the rim and the gripping solution (less slip than
    # the demand needs: the contact, below its limit there, passes what the demand needs), and the
    # gripping solution is within reach.
    if grips:
        between = min(rim, target) <= v <= max(rim, target)
        if abs(target - v) <= reach and (not previous.sliding or between):
            return WheelState(target, False, demand, slip_for)
        if between:  # less slip than the demand needs: the ground falls back towards it, continuously
            moved = v + math.copysign(reach, target - v)
            slip = 0.0 if rim == 0.0 else (rim - moved) / abs(rim)
            return WheelState(moved, True, max(-limit, min(limit, demand)), slip)
    force = math.copysign(limit, rim - v) if rim != v else 0.0
    moved = v + dt * (accel_per_force * force + carried)
    # The resistance brakes the ground motion; it cannot reverse it.
    moved = math.copysign(max(0.0, abs(moved) - dt * accel_per_force * abs(resistance)), moved)
    if _opposite(rim - moved, rim - v):
        moved = rim  # kinetic friction ends the sliding; it does not reverse it
    if grips and (moved - target) * (v - target) <= 0.0:
        return WheelState(target, False, demand, slip_for)  # caught up: grips again
    slip = 0.0 if rim == 0.0 else max(-1.0, min(1.0, (rim - moved) / abs(rim)))
    return WheelState(moved, True, force, slip)


def skid_force(velocity: float, compliance: float, capacity: float) -> float:
    """Return the lateral acceleration (m/s^2) the tyres give at lateral slip velocity `velocity` (T.7)."""
    if velocity == 0.0:
        return 0.0
    knee = 0.5 * compliance * capacity
    if abs(velocity) <= knee:
        return -velocity / compliance
    return -math.copysign(capacity - capacity * capacity * compliance / (4.0 * abs(velocity)), velocity)


def skid_slip(demand: float, compliance: float, capacity: float) -> float:
    """Return the lateral slip velocity (m/s) at which the tyres give `demand` (m/s^2), eq. T.7's inverse;
    nan at or beyond the capacity."""
    a = abs(demand)
    if a >= capacity:
        return math.nan
    if a <= 0.5 * capacity:
        return -compliance * demand
    return -math.copysign(capacity * capacity * compliance / (4.0 * (capacity - a)), demand)


class SkidState(NamedTuple):
    """The body's lateral skid after a step: slip velocity at the axle (m/s, + to the left), whether
    it slides, and the lateral acceleration (m/s^2) the tyres gave."""

    velocity: float
    sliding: bool
    force: float


SKID_AT_REST = SkidState(0.0, False, 0.0)


def skid_step(previous: SkidState, demand: float, compliance: float, capacity: float, dt: float) -> SkidState:
    """Return the lateral skid over `dt` s when the body needs the lateral acceleration `demand` (m/s^2).

    Gripping, the slip velocity is the curve's (quasi-static: the thesis's
    plant on its linear part). Beyond the capacity, or where the gripping
    solution is farther than the tyres can move the body in one step, it
    slides: the tyres give -sgn(v) A and dv/dt = -sgn(v) A - demand, until
    v meets the gripping solution. The tyres never give energy: their force
    is against the slip velocity.
    """
    v = previous.velocity
    target = skid_slip(demand, compliance, capacity)
    grips = not math.isnan(target)  # the tyres can give the demand
    reach = dt * (capacity + abs(demand))
    if grips:
        # Less skid than the demand needs (between 0 and the solution): the tyres give less than
        # needed and the skid grows towards the solution, continuously.
        between = min(0.0, target) <= v <= max(0.0, target)
        if abs(target - v) <= reach and (not previous.sliding or between):
            return SkidState(target, False, demand)
        if between:
            moved = v + math.copysign(reach, target - v)
            return SkidState(moved, True, skid_force(moved, compliance, capacity))
    force = -math.copysign(capacity, v) if v != 0.0 else math.copysign(capacity, demand)
    moved = v + dt * (force - demand)
    if grips and (moved - target) * (v - target) <= 0.0:
        return SkidState(target, False, demand)  # caught up: grips
    if _opposite(moved, v):  # through zero: the friction turns with the skid
        rest = dt - v / (demand - force)
        if not grips:  # the demand beyond the capacity: sliding on, the other way
            force = math.copysign(capacity, demand)
            moved = rest * (force - demand)
        else:  # now less skid than the demand needs: it grows towards the solution
            moved = math.copysign(min(abs(target), rest * abs(demand)), target)
            force = skid_force(moved, compliance, capacity)
    return SkidState(moved, True, force)


def _opposite(a: float, b: float) -> bool:
    """Whether a and b have strictly opposite signs (a product would underflow for tiny values)."""
    return (a > 0.0 and b < 0.0) or (a < 0.0 and b > 0.0)
