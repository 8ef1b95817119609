"""Friction-limited tyres and deformable ground: the force a wheel can pass to the floor.

Two slip curves, both monotone in the slip ratio s = (u - v) / |u| (u the
rim speed, v the ground speed; s > 0 drives, s < 0 brakes), both bounded:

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

`SoilContact` — a rigid wheel on deformable soil with Bekker's parameters
(Bekker, "Theory of Land Locomotion", 1956; Wong, "Theory of Ground
Vehicles", 4th ed., 2008, ch. 2). Static sinkage and compaction resistance
of a wheel of diameter D and width b under a load W (Bekker)::

    z0  = (3 W / ((3 - n) (k_c + b k_phi) sqrt(D)))^(2 / (2n + 1))          (T.3)
    R_c = (3 W / sqrt(D))^((2n + 2)/(2n + 1))
          / ((3 - n)^((2n + 2)/(2n + 1)) (n + 1) (k_c + b k_phi)^(1/(2n + 1)))  (T.4)

so R_c / W grows as W^(1 / (2n + 1)): the more loaded wheel rolls harder.
(Slip sinkage, the wheel digging itself in as it spins, is left out: with
Lyasko's law the X80's wheels bury themselves at the first start-up.) The
speed term: the sand ahead of the rut, of cross-section b z0 and bulk
density rho, is set moving at the wheel's speed v, which takes the momentum
flux (a first-principles estimate of bulldozing's inertia, not from a table)::

    R_v = rho b z0 v^2                                                      (T.6)

Traction from the soil's shear strength
(Mohr-Coulomb, c + p tan phi) developed along the contact length
l = sqrt(D z) with Janosi and Hanamoto's shear-displacement law (shear
modulus K)::

    F(s) = (A c + W tan phi) (1 - K / (s l) (1 - exp(-s l / K))),  A = b l   (T.5)

whose inverse is found on a table (monotone in s).

`skid_slip`, `skid_step` — the lateral skid. The body's lateral slip
velocity v at the axle against the lateral acceleration a the tyres must
give it (centripetal and yaw start-up, a = V w + d dw/dt), with a lateral
compliance k (s) and the tyres' lateral capacity A (m/s^2), Dugoff's shape
again, in slip velocity (its linear part is the seed's plant, v = -k a)::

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
from bisect import bisect_left
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

from rlsdrive import checks
from rlsdrive.sim.arrays import Floats

__all__ = [
    "MAX_SLIP",
    "SKID_AT_REST",
    "BekkerSoil",
    "SkidState",
    "SoilContact",
    "WheelState",
    "bulldozing",
    "dugoff_force",
    "dugoff_slip",
    "skid_force",
    "skid_slip",
    "skid_step",
    "table_slip",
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
    """The slip ratio passing `demand` = F / N on Dugoff's curve (eq. T.2); nan at or beyond mu."""
    f, mu = abs(demand), friction
    if f >= mu:
        return math.nan
    s = f / (stiffness + f) if f <= 0.5 * mu else mu * mu / (4.0 * stiffness * (mu - f) + mu * mu)
    return math.copysign(s, demand)


@dataclass(frozen=True, slots=True)
class BekkerSoil:
    """A deformable soil's Bekker and shear parameters (SI units), and where they come from.

    Attributes
    ----------
    n : float
        Sinkage exponent.
    k_c, k_phi : float
        Cohesive and frictional moduli of deformation, in N/m^(n+1) and N/m^(n+2).
    cohesion : float
        c, in Pa.
    friction_angle : float
        phi, in rad.
    shear_modulus : float
        Janosi-Hanamoto K, in m.
    density : float
        Bulk density, in kg/m^3 (the bulldozed sand's inertia, eq. T.6).
    source : str
        The table the values are from.
    """

    n: float
    k_c: float
    k_phi: float
    cohesion: float
    friction_angle: float
    shear_modulus: float
    density: float
    source: str

    def __post_init__(self) -> None:
        checks.in_range("BekkerSoil", "n", self.n, 0.0, 3.0, low_open=True, high_open=True)
        for name in ("k_c", "cohesion"):
            checks.non_negative("BekkerSoil", name, getattr(self, name))
        checks.positive("BekkerSoil", "k_phi", self.k_phi)
        checks.in_range("BekkerSoil", "friction_angle", self.friction_angle, 0.0, math.pi / 2, high_open=True)
        checks.positive("BekkerSoil", "shear_modulus", self.shear_modulus, "m")
        checks.positive("BekkerSoil", "density", self.density, "kg/m^3")


_TABLE_POINTS = 400


@dataclass(frozen=True)
class SoilContact:
    """A rigid wheel (diameter, width in m) on `soil` under a static load (N): eqs. T.3 to T.5."""

    soil: BekkerSoil
    diameter: float
    width: float
    load: float

    def __post_init__(self) -> None:
        checks.positive("SoilContact", "diameter", self.diameter, "m")
        checks.positive("SoilContact", "width", self.width, "m")
        checks.positive("SoilContact", "load", self.load, "N")

    @cached_property
    def _modulus(self) -> float:
        return self.soil.k_c + self.width * self.soil.k_phi

    @cached_property
    def sinkage(self) -> float:
        """z0 at rest, in m (eq. T.3)."""
        n = self.soil.n
        base = 3.0 * self.load / ((3.0 - n) * self._modulus * math.sqrt(self.diameter))
        return float(base ** (2.0 / (2.0 * n + 1.0)))

    @cached_property
    def compaction(self) -> float:
        """R_c / W at rest (eq. T.4): the rolling-resistance coefficient of the sinkage."""
        n = self.soil.n
        power = (2.0 * n + 2.0) / (2.0 * n + 1.0)
        resistance = (3.0 * self.load / math.sqrt(self.diameter)) ** power / (
            (3.0 - n) ** power * (n + 1.0) * self._modulus ** (1.0 / (2.0 * n + 1.0))
        )
        return float(resistance / self.load)

    @cached_property
    def sand_inertia(self) -> float:
        """rho b z0, in kg/m^2: the bulldozed sand's mass per metre driven and metre of speed (eq. T.6)."""
        return self.soil.density * self.width * self.sinkage

    def bulldozing(self, speed: float) -> float:
        """R_v / W at ground speed `speed` (m/s), eq. T.6: the resistance the sand's inertia adds."""
        return bulldozing(self.sand_inertia, speed, self.load)

    @cached_property
    def _strength(self) -> tuple[float, float]:
        """(A c + W tan phi) / W and s l / K at s = 1."""
        length = math.sqrt(self.diameter * self.sinkage)
        area = self.width * length
        strength = (area * self.soil.cohesion + self.load * math.tan(self.soil.friction_angle)) / self.load
        return strength, length / self.soil.shear_modulus

    def _shape(self, x: float) -> float:
        # 1 - (1 - e^-x) / x, written to keep its precision as x -> 0 (where it is x / 2).
        if x < 1e-6:
            return max(0.0, 0.5 * x)
        return 1.0 + math.expm1(-x) / x

    @cached_property
    def limit(self) -> float:
        """The largest traction per unit load, at full slip (eq. T.5 at s = 1)."""
        strength, scale = self._strength
        return strength * self._shape(scale)

    def force(self, slip: float) -> float:
        """Traction per unit load at slip ratio `slip` (eq. T.5; odd in s)."""
        strength, scale = self._strength
        s = max(-1.0, min(1.0, slip))
        return math.copysign(strength * self._shape(abs(s) * scale), s)

    @cached_property
    def table(self) -> tuple[list[float], list[float]]:
        """(slips, forces): eq. T.5 tabulated, dense at small slip, for `table_slip`."""
        slips = [(k / _TABLE_POINTS) ** 2 for k in range(_TABLE_POINTS + 1)]
        return slips, [self.force(s) for s in slips]

    def slip(self, demand: float) -> float:
        """The slip ratio that passes `demand` = F / W; nan at or beyond the limit."""
        slips, forces = self.table
        return table_slip(slips, forces, demand)


def bulldozing(sand_inertia: float, speed: float, load: float) -> float:
    """R_v / W (eq. T.6) from rho b z0 (`SoilContact.sand_inertia`), ground speed (m/s) and load (N)."""
    return sand_inertia * speed * speed / load


def table_slip(slips: Floats, forces: Floats, demand: float) -> float:
    """The slip passing `demand` = F / W on a tabulated monotone curve (linear between points); nan at
    or beyond its last force."""
    f = abs(demand)
    last = len(forces) - 1
    if f >= forces[last]:
        return math.nan
    k = max(bisect_left(forces, f), 1)
    share = (f - forces[k - 1]) / (forces[k] - forces[k - 1])
    return math.copysign(slips[k - 1] + share * (slips[k] - slips[k - 1]), demand)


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

    Gripping, the ground speed is u - s |u| (the quasi-static tyre: the seed's plant). Beyond the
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
    """The lateral acceleration (m/s^2) the tyres give at lateral slip velocity `velocity` (eq. T.7)."""
    if velocity == 0.0:
        return 0.0
    knee = 0.5 * compliance * capacity
    if abs(velocity) <= knee:
        return -velocity / compliance
    return -math.copysign(capacity - capacity * capacity * compliance / (4.0 * abs(velocity)), velocity)


def skid_slip(demand: float, compliance: float, capacity: float) -> float:
    """The lateral slip velocity (m/s) at which the tyres give `demand` (m/s^2), eq. T.7's inverse;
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
    """The lateral skid over `dt` s when the body needs the lateral acceleration `demand` (m/s^2).

    Gripping, the slip velocity is the curve's (quasi-static: the seed's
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
