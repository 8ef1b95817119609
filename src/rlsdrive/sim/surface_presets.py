"""The floor presets by name: their values, where they come from, and the stored calibration.

Three floors (carpet, cement, plywood) have two knobs fitted to the thesis's
open-loop errors (`CALIBRATED_FIELDS`, read from ``calibration.json`` on first
use, never at import); ice, gravel and sand are extrapolated from the
literature; mixed is bands of the three calibrated ones.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import replace
from functools import cache
from importlib import resources
from types import MappingProxyType
from typing import Any

from rlsdrive.datatypes import X80PRO
from rlsdrive.sim.soil import BekkerSoil
from rlsdrive.sim.surface import Floor, Surface, ZonedSurface

__all__ = [
    "CALIBRATED_FIELDS",
    "DRY_SAND",
    "GRAVEL_FRICTION",
    "ICE_FRICTION",
    "TURN_SLIP_LENGTH",
    "get_surface",
    "get_uniform_surface",
    "load_calibration",
    "surface_names",
    "surfaces",
    "uniform_surface_names",
]


WONG = "J. Y. Wong, Theory of Ground Vehicles, 4th ed., Wiley, 2008"

TURN_SLIP_LENGTH = X80PRO.wheel_radius
"""Turn-slip length of every floor, in m: the X80Pro's wheel radius, the scale the Magic Formula
gives turn slip (R0 phi, R0 the unloaded radius: H. B. Pacejka, Tire and Vehicle Dynamics, 3rd
ed., 2012, ch. 4). With it an arc keeps about the yaw rate a turn on the spot keeps, as the
MuJoCo plant and an independent plant say (docs/simulation.md, "The cause: yaw lost on arcs")."""

PLYWOOD_FRICTION = 0.8
"""Assumed; chosen so that the calibrated open-loop row holds (docs/simulation.md)."""

ICE_FRICTION = 0.1
"""Peak friction coefficient of a rubber tyre on ice (Wong 2008, table 1.3: peak 0.1, sliding 0.07)."""

GRAVEL_FRICTION = 0.6
"""Peak friction coefficient of a tyre on gravel (Wong 2008, table 1.3: peak 0.6, sliding 0.55)."""

DRY_SAND = BekkerSoil(
    n=1.1,
    k_c=0.99e3,
    k_phi=1528.43e3,
    cohesion=1.04e3,
    friction_angle=math.radians(28.0),
    shear_modulus=0.01,
    density=1600.0,
    source="dry sand of the Land Locomotion Laboratory: n = 1.1, k_c = 0.99 kN/m^(n+1), "
    f"k_phi = 1528.43 kN/m^(n+2), c = 1.04 kPa, phi = 28 deg ({WONG}, table 2.3); "
    "K = 1 cm, assumed: the order Wong gives for sand (ch. 2.4); "
    "bulk density 1600 kg/m^3, assumed (dry sand is 1400 to 1700)",
)
"""The `sand` preset's soil."""

# Values before calibration; `calibration.json` overrides the calibrated fields.
_BASE_SURFACES = {
    "carpet": Surface(
        name="carpet",
        description="low-pile carpet: soft, grippy, scrubs in turns",
        rolling_resistance=0.06,
        slip_stiffness=10.0,
        turn_resistance=0.2,
        tyre_asymmetry=0.03,
        compression_stiffness=1.5e4,
        contact_spread=0.01,
        lateral_compliance=0.005,
        irregularity=0.1,
        grip_irregularity=0.025,
        correlation_length=0.4,
        friction=0.9,
        turn_slip_length=TURN_SLIP_LENGTH,
        sources="mu assumed (a grippy pile; no rubber-on-carpet figure in Wong 2008)",
    ),
    "cement": Surface(
        name="cement",
        description="smooth cement: hard, dusty patches and cracks",
        rolling_resistance=0.03,
        slip_stiffness=6.0,
        turn_resistance=0.35,
        tyre_asymmetry=0.05,
        compression_stiffness=3.0e4,
        contact_spread=0.0,
        lateral_compliance=0.01,
        irregularity=0.15,
        grip_irregularity=0.04,
        correlation_length=0.3,
        friction=0.85,
        turn_slip_length=TURN_SLIP_LENGTH,
        sources=f"mu: dry concrete, peak 0.8 to 0.9 ({WONG}, table 1.3)",
    ),
    "plywood": Surface(
        name="plywood",
        description="varnished plywood sheets: slippery, seams between sheets",
        rolling_resistance=0.03,
        slip_stiffness=4.0,
        turn_resistance=0.45,
        tyre_asymmetry=0.08,
        compression_stiffness=5.0e4,
        contact_spread=0.0,
        lateral_compliance=0.015,
        irregularity=0.2,
        grip_irregularity=0.05,
        correlation_length=0.3,
        friction=PLYWOOD_FRICTION,
        turn_slip_length=TURN_SLIP_LENGTH,
        sources="mu assumed (varnished wood: no figure in Wong 2008, whose dry concrete is 0.8 to 0.9)",
    ),
    "ice": Surface(
        name="ice",
        description="ice: a rubber tyre grips at most a tenth of its load (not calibrated: no thesis data)",
        rolling_resistance=0.01,
        slip_stiffness=4.0,
        turn_resistance=0.05,
        tyre_asymmetry=0.05,
        compression_stiffness=5.0e5,
        contact_spread=0.0,
        lateral_compliance=0.05,
        irregularity=0.4,
        grip_irregularity=0.1,
        correlation_length=0.5,
        friction=ICE_FRICTION,
        turn_slip_length=TURN_SLIP_LENGTH,
        sources=f"mu: ice, peak 0.1 (sliding 0.07) ({WONG}, table 1.3); "
        "slip stiffness: the tyre's own, as on plywood; turn scrub: at most mu (it is friction)",
    ),
    "gravel": Surface(
        name="gravel",
        description="compacted gravel: a rigid, stony contact of middling grip (not calibrated)",
        rolling_resistance=0.03,
        slip_stiffness=5.0,
        turn_resistance=0.35,
        tyre_asymmetry=0.05,
        compression_stiffness=3.0e4,
        contact_spread=0.02,
        lateral_compliance=0.02,
        irregularity=0.4,
        grip_irregularity=0.1,
        correlation_length=0.1,
        friction=GRAVEL_FRICTION,
        turn_slip_length=TURN_SLIP_LENGTH,
        sources=f"mu: gravel, peak 0.6 (sliding 0.55) ({WONG}, table 1.3); the rest assumed, as cement "
        "with a rougher, stonier field (loose gravel's ruts are not modelled)",
    ),
    "sand": Surface(
        name="sand",
        description="dry loose sand: the wheels sink, compact it and shear it (not calibrated)",
        rolling_resistance=0.01,
        slip_stiffness=3.0,
        turn_resistance=0.2,
        tyre_asymmetry=0.05,
        compression_stiffness=8.0e3,
        contact_spread=0.04,
        lateral_compliance=0.03,
        irregularity=0.3,
        grip_irregularity=0.075,
        correlation_length=0.3,
        friction=math.tan(DRY_SAND.friction_angle),
        turn_slip_length=TURN_SLIP_LENGTH,
        soil=DRY_SAND,
        sources=f"soil: {DRY_SAND.source}; rolling_resistance: the tyre's own losses, the soil's compaction "
        "resistance (Bekker) comes on top; turn scrub assumed, below the soil's shear strength",
    ),
}

CALIBRATED_FIELDS = ("turn_resistance", "compression_stiffness")
"""The two knobs per floor that `rlsdrive sim calibrate` fits to the thesis's open-loop errors:
how much a turn scrubs, and how far the wheels sink into the floor."""


def load_calibration() -> dict[str, Any]:
    """Load the stored calibration (``rlsdrive/sim/calibration.json``), or {} if absent."""
    resource = resources.files("rlsdrive.sim").joinpath("calibration.json")
    if not resource.is_file():
        return {}
    data: dict[str, Any] = json.loads(resource.read_text(encoding="utf-8"))
    return data


@cache
def surfaces() -> Mapping[str, Floor]:
    """Floor presets by name: carpet, cement, plywood (calibrated), ice, gravel and sand
    (extrapolated), and mixed (bands of the three calibrated floors).

    The calibration file is read on the first call, not at import.
    """
    calibrated = load_calibration().get("surfaces", {})
    uniform = {}
    for name, base in _BASE_SURFACES.items():
        knobs = calibrated.get(name, {}).get("parameters", {})
        values: dict[str, Any] = {k: float(knobs[k]) for k in CALIBRATED_FIELDS if k in knobs}
        uniform[name] = replace(base, **values)
    mixed = ZonedSurface(
        name="mixed",
        description="bands of carpet, cement and plywood, 11 m each across x "
        "(warehouse aisles start on carpet, cross cement, end on plywood)",
        surfaces=(uniform["carpet"], uniform["cement"], uniform["plywood"]),
        band=11.0,
    )
    return MappingProxyType({**uniform, "mixed": mixed})


def surface_names() -> tuple[str, ...]:
    """Names of the surface presets."""
    return tuple(surfaces())


def uniform_surface_names() -> tuple[str, ...]:
    """Names of the uniform surface presets (no bands)."""
    return tuple(name for name, floor in surfaces().items() if isinstance(floor, Surface))


def get_surface(surface: str | Floor) -> Floor:
    """Return a preset by name (or a floor as is); unknown names raise `ValueError`."""
    if isinstance(surface, Surface | ZonedSurface):
        return surface
    presets = surfaces()
    try:
        return presets[surface]
    except KeyError:
        raise ValueError(f"unknown surface {surface!r}; choose from {', '.join(presets)}") from None


def get_uniform_surface(surface: str | Surface) -> Surface:
    """Return a uniform surface preset by name; a banded floor raises `ValueError`."""
    floor = get_surface(surface)
    if not isinstance(floor, Surface):
        raise ValueError(f"{floor.name!r} is not a uniform surface")
    return floor
