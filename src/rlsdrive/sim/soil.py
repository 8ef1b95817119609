"""Deformable ground: the force a wheel can pass to a soil, and the resistance it meets.

A rigid wheel on deformable soil (`SoilContact`) with Bekker's parameters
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

Like the tyre's (`rlsdrive.sim.tyre`), the inverse returns nan where no slip
passes the demand (a float, not None: numba compiles `bulldozing` and
`table_slip`, `rlsdrive.sim.compiled`).
"""

from __future__ import annotations

import math
from bisect import bisect_left
from dataclasses import dataclass
from functools import cached_property

from rlsdrive import checks
from rlsdrive.sim.arrays import Floats

__all__ = ["BekkerSoil", "SoilContact", "bulldozing", "table_slip"]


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
        """Return the slip ratio that passes `demand` = F / W; nan at or beyond the limit."""
        slips, forces = self.table
        return table_slip(slips, forces, demand)


def bulldozing(sand_inertia: float, speed: float, load: float) -> float:
    """R_v / W (eq. T.6) from rho b z0 (`SoilContact.sand_inertia`), ground speed (m/s) and load (N)."""
    return sand_inertia * speed * speed / load


def table_slip(slips: Floats, forces: Floats, demand: float) -> float:
    """Return the slip passing `demand` = F / W on a tabulated monotone curve (linear between points); nan at
    or beyond its last force."""
    f = abs(demand)
    last = len(forces) - 1
    if f >= forces[last]:
        return math.nan
    k = max(bisect_left(forces, f), 1)
    share = (f - forces[k - 1]) / (forces[k] - forces[k - 1])
    return math.copysign(slips[k - 1] + share * (slips[k] - slips[k - 1]), demand)
