"""The simulated robot in steady motion on a surface: the kinematic parameters the physics gives.

A record's truth, the parameters an estimator should find (`effective_params`),
comes from the same constants the step runs on (loaded radii, the soil's
contacts, the tyres' slip stiffnesses) without running it: the steady slips
that pass the rolling resistance (and the turn scrub), and the effective
wheel separation; the floor's irregularities average out, acceleration transients
are left aside.
"""

from __future__ import annotations

import math

from rlsdrive.datatypes import KinematicParams
from rlsdrive.sim.robot_physics import RobotPhysics
from rlsdrive.sim.soil import SoilContact
from rlsdrive.sim.surface import Surface
from rlsdrive.sim.tyre import dugoff_slip

__all__ = ["SteadyState", "slip_stiffnesses"]


class SteadyState:
    """`physics`'s wheels on any surface: their loaded geometry, soil contacts and steady slips,
    each surface's worked out once (the base of `rlsdrive.sim.plant.Plant`)."""

    def __init__(self, physics: RobotPhysics) -> None:
        self.physics = physics
        self._loads = physics.wheel_loads()
        self._geometry_cache: dict[int, tuple[float, float, float]] = {}
        self._soil_cache: dict[int, tuple[SoilContact, SoilContact] | None] = {}
        self._params_cache: dict[tuple[Surface, float], KinematicParams] = {}  # `effective_params`

    def wheel_geometry(self, surface: Surface) -> tuple[float, float, float]:
        """Return the loaded radii (right, left) and effective wheel separation on `surface`, in m."""
        key = id(surface)
        cached = self._geometry_cache.get(key)
        if cached is None:
            g, p = self.physics.geometry, self.physics
            load_right, load_left = self._loads
            cached = (
                g.wheel_radius_right * (1.0 + p.radius_error_right)
                - load_right / surface.compression_stiffness,
                g.wheel_radius_left * (1.0 + p.radius_error_left) - load_left / surface.compression_stiffness,
                g.wheel_separation * (1.0 + p.wheel_separation_error) * (1.0 + surface.contact_spread),
            )
            self._geometry_cache[key] = cached
        return cached

    def soil_contacts(self, surface: Surface) -> tuple[SoilContact, SoilContact] | None:
        """Return the drive wheels' contacts (right, left) with `surface`'s soil under their static loads."""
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
        """Return the rolling-resistance coefficient of `surface` for this robot at rest: the tyres' own and,
        on a soil, the compaction resistance of both wheels' sinkage (Bekker, eq. T.4), load-weighted."""
        soil = self.soil_contacts(surface)
        if soil is None:
            return surface.rolling_resistance
        right, left = self._loads
        return surface.rolling_resistance + (right * soil[0].compaction + left * soil[1].compaction) / (
            right + left
        )

    def steady_slips(self, surface: Surface, demand: float, speed: float = 0.0) -> tuple[float, float]:
        """Return the slips (right, left) that pass a steady force per unit load `demand` on `surface` (on a
        soil, its compaction resistance added, and the bulldozed sand's at the wheels' ground speed
        `speed`, m/s); the largest slip where none passes it."""
        stiff_r, stiff_l = slip_stiffnesses(surface)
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
        """Return the kinematic parameters this robot shows on `surface` in steady motion.

        alpha, beta from straight driving, gamma, psi from turning on the
        spot (the four-parameter model cannot hold both exactly): loaded
        radii, steady slip from rolling resistance (and turn scrub in turns),
        effective wheel separation; the floor's irregularities average out and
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
        turning = g.wheel_separation / b_e
        return KinematicParams(
            alpha=rho_r * (1.0 - straight_r) / g.wheel_radius_right,
            beta=rho_l * (1.0 - straight_l) / g.wheel_radius_left,
            gamma=rho_r * (1.0 - turn_r) / g.wheel_radius_right * turning,
            psi=rho_l * (1.0 - turn_l) / g.wheel_radius_left * turning,
        )


_PARAMS_KEPT = 256
"""`Plant.effective_params` answers kept (a robot asks at rest, and on the move at many speeds)."""


def slip_stiffnesses(surface: Surface) -> tuple[float, float]:
    """Return the tyres' slip stiffnesses (right, left) on `surface`: C_s (1 - a) and C_s (1 + a)."""
    return surface.slip_stiffness * (1.0 - surface.tyre_asymmetry), surface.slip_stiffness * (
        1.0 + surface.tyre_asymmetry
    )
