"""Physical parameters of the simulated robot, its floors and its sensors.

The plant is written in physical quantities (radii, wheelbase, loads, slip
stiffness, motor lag), never in the estimator's alpha..psi: the kinematic
parameters an estimator finds on a simulated floor are an *outcome* of the
physics. `docs/simulation.md` gives the equations and every preset's values.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields, replace
from functools import cache
from importlib import resources
from types import MappingProxyType
from typing import Any

from rlsdrive import checks
from rlsdrive.datatypes import GRAVITY, X80PRO, RobotGeometry
from rlsdrive.sim.soil import BekkerSoil

__all__ = [
    "CALIBRATED_FIELDS",
    "DROPOUT_SENSORS",
    "DRY_SAND",
    "GRAVEL_FRICTION",
    "ICE_FRICTION",
    "SENSORS",
    "SENSOR_MODELS",
    "WHITE_SENSORS",
    "X80_PHYSICS",
    "Floor",
    "RobotPhysics",
    "SensorModel",
    "Surface",
    "ZonedSurface",
    "band_index",
    "get_surface",
    "get_uniform_surface",
    "load_calibration",
    "surface_names",
    "surfaces",
    "uniform_surface_names",
]


def _check(owner: object, strict: tuple[str, ...] = ()) -> None:
    """Every number of a preset finite; the `strict` ones > 0."""
    name = type(owner).__name__
    for f in fields(owner):  # type: ignore[arg-type]
        value = getattr(owner, f.name)
        if isinstance(value, float | int) and not isinstance(value, bool):
            (checks.positive if f.name in strict else checks.finite)(name, f.name, value)


@dataclass(frozen=True, slots=True)
class RobotPhysics:
    """The real robot behind the nominal geometry.

    Attributes
    ----------
    geometry : RobotGeometry
        The nominal geometry the controller believes in.
    radius_error_right, radius_error_left : float
        Manufacturing error of each unloaded wheel radius, relative (0.002 = +0.2 %).
    wheelbase_error : float
        Relative error of the nominal wheelbase: the true distance between the
        wheels' mid-planes is b (1 + error).
    caster_load_share : float
        Fraction of the weight carried by the caster, in [0, 1).
    load_imbalance : float
        Right-wheel load minus left-wheel load over their sum (battery placement).
    com_offset : float
        Centre of mass ahead (+) or behind (-) the wheel axle, in m.
    motor_time_constant : float
        First-order lag of the wheel-speed loop, in s.
    max_wheel_acceleration : float
        Acceleration limit of each wheel, in rad/s^2.
    encoder_counts : int
        Encoder counts per wheel revolution; speed commands are whole counts/s.
    timer_resolution : float
        Resolution of the motor board's timed commands, in s.
    wheel_width : float
        Width of a drive wheel's contact, in m (it carries the load on soft ground).
    """

    geometry: RobotGeometry
    radius_error_right: float
    radius_error_left: float
    wheelbase_error: float
    caster_load_share: float
    load_imbalance: float
    com_offset: float
    motor_time_constant: float
    max_wheel_acceleration: float
    encoder_counts: int
    timer_resolution: float
    wheel_width: float

    def __post_init__(self) -> None:
        _check(self, ("motor_time_constant", "max_wheel_acceleration", "timer_resolution", "wheel_width"))
        checks.in_range("RobotPhysics", "caster_load_share", self.caster_load_share, 0.0, 1.0, high_open=True)
        checks.in_range(
            "RobotPhysics", "load_imbalance", self.load_imbalance, -1.0, 1.0, low_open=True, high_open=True
        )
        checks.positive("RobotPhysics", "encoder_counts", self.encoder_counts)

    @property
    def count_quantum(self) -> float:
        """One encoder count, in rad: the step of the board's speed commands in rad/s (one count/s)."""
        return 2.0 * math.pi / self.encoder_counts

    def wheel_loads(self) -> tuple[float, float]:
        """Static normal loads (N_R, N_L) on the drive wheels, in N."""
        drive = self.geometry.mass * GRAVITY * (1.0 - self.caster_load_share)
        return 0.5 * drive * (1.0 + self.load_imbalance), 0.5 * drive * (1.0 - self.load_imbalance)


@dataclass(frozen=True, slots=True)
class Surface:
    """A floor, in the quantities that make a wheel slip.

    Attributes
    ----------
    name, description : str
        Preset name and a line on what it stands for.
    rolling_resistance : float
        Rolling-resistance coefficient c_rr (force / normal load); it stands
        for every steady along-track loss (pile, dust, flexing boards).
    slip_stiffness : float
        Longitudinal slip stiffness C_s: traction force / (normal load x slip ratio).
    turn_resistance : float
        Scrubbing resistance of a turn, as a longitudinal force per unit load
        that each wheel must add to turn (caster and contact patches scrub).
        Calibrated.
    tyre_asymmetry : float
        Difference of grip between the two tyres on this floor (tread wear,
        compound): the right tyre's slip stiffness is C_s (1 - a), the left's
        C_s (1 + a). Positive a makes the robot curve to the right.
    compression_stiffness : float
        Tyre-plus-floor vertical stiffness, in N/m; the loaded radius is
        r (1 + error) - N / stiffness. Calibrated.
    contact_spread : float
        Relative change of the effective wheelbase on this floor (contact
        patches wider or narrower than the nominal track).
    lateral_compliance : float
        Lateral skid velocity per unit lateral acceleration at the axle, in s.
    irregularity : float
        Relative standard deviation of the floor's rolling resistance along the
        path (seams, patches: the seed's "difformités").
    grip_irregularity : float
        Relative standard deviation of the tyres' slip stiffness along the path
        (the same patches, whose grip varies less than their resistance).
    correlation_length : float
        Length scale of those irregularities, in m.
    friction : float
        Peak tyre-floor friction coefficient mu: no wheel passes more than mu
        times its load (Dugoff's slip curve, `rlsdrive.sim.tyre`). On a soil,
        the soil's shear strength takes its place.
    soil : BekkerSoil or None
        A deformable floor's soil (`rlsdrive.sim.soil.BekkerSoil`): sinkage,
        compaction resistance and shear traction instead of a tyre on a rigid floor.
    sources : str
        Where the friction and soil values come from.
    """

    name: str
    description: str
    rolling_resistance: float
    slip_stiffness: float
    turn_resistance: float
    tyre_asymmetry: float
    compression_stiffness: float
    contact_spread: float
    lateral_compliance: float
    irregularity: float
    grip_irregularity: float
    correlation_length: float
    friction: float
    soil: BekkerSoil | None = None
    sources: str = ""

    def __post_init__(self) -> None:
        _check(self, ("slip_stiffness", "compression_stiffness", "correlation_length", "friction"))
        checks.in_range(
            "Surface", "tyre_asymmetry", self.tyre_asymmetry, -0.5, 0.5, low_open=True, high_open=True
        )
        for name in (
            "rolling_resistance",
            "turn_resistance",
            "lateral_compliance",
            "irregularity",
            "grip_irregularity",
        ):
            checks.non_negative("Surface", name, getattr(self, name))


@dataclass(frozen=True, slots=True)
class ZonedSurface:
    """A floor made of bands of several surfaces, across the x axis.

    Band k covers band * k <= x < band * (k + 1) and is made of
    ``surfaces[k mod len(surfaces)]``: a robot driving along x crosses from one
    surface to the next every `band` metres.

    Attributes
    ----------
    name, description : str
        Preset name and a line on what it stands for.
    surfaces : tuple of Surface
        The surfaces, in the order the bands repeat.
    band : float
        Width of each band, in m.
    """

    name: str
    description: str
    surfaces: tuple[Surface, ...]
    band: float

    def __post_init__(self) -> None:
        if not self.surfaces:
            raise ValueError("ZonedSurface.surfaces needs at least one surface")
        checks.positive("ZonedSurface", "band", self.band, "m")

    def surface_at(self, x: float, y: float) -> Surface:
        """The surface under the point (x, y), in m."""
        return self.surfaces[band_index(x, self.band, len(self.surfaces))]

    @property
    def correlation_length(self) -> float:
        """Shortest correlation length of its surfaces' irregularities, in m."""
        return min(s.correlation_length for s in self.surfaces)

    def map(self, change: Callable[[Surface], Surface]) -> ZonedSurface:
        """The same bands with every surface changed by `change`."""
        return replace(self, surfaces=tuple(change(s) for s in self.surfaces))


Floor = Surface | ZonedSurface
"""A uniform surface or a floor of bands."""


def band_index(x: float, band: float, count: int) -> int:
    """Which of `count` bands `band` m wide, repeating along x, covers x (m); a uniform floor is one
    band of infinite width."""
    return math.floor(x / band) % count


@dataclass(frozen=True, slots=True)
class SensorModel:
    """Indoor positioning system and compass.

    Attributes
    ----------
    position_noise : float
        Standard deviation of the white jitter of each position coordinate, in m.
    position_bias : float
        Standard deviation of each coordinate's smooth, position-dependent
        error (beacon geometry, speed of sound), in m.
    position_bias_length : float
        Length scale over which that error changes, in m.
    position_rate : float
        Update rate of the positioning system, in Hz.
    position_latency : float
        Age of a position sample when it becomes readable, in s.
    heading_noise : float
        Standard deviation of a compass reading, in rad.
    heading_bias : float
        Standard deviation of the compass's constant bias, drawn once per run, in rad.
    heading_deviation : float
        Amplitude of the compass's heading-dependent deviation (soft/hard-iron
        residual, one cycle per turn), in rad; its phase is drawn once per run.
    heading_rate : float
        Update rate of the compass, in Hz.
    dropouts : tuple of (x_min, y_min, x_max, y_max)
        Rectangles of the floor, in m, where the beacons cannot see the robot:
        no new position arrives while it is inside, the last one stays
        readable (stale), as a hedgehog behind a shelf.
    """

    position_noise: float
    position_bias: float
    position_bias_length: float
    position_rate: float
    position_latency: float
    heading_noise: float
    heading_bias: float
    heading_deviation: float
    heading_rate: float
    dropouts: tuple[tuple[float, float, float, float], ...] = ()

    def __post_init__(self) -> None:
        _check(self, ("position_rate", "heading_rate", "position_bias_length"))
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, float | int):
                checks.non_negative("SensorModel", f.name, value)
        for zone in self.dropouts:
            if len(zone) != 4 or not (zone[0] < zone[2] and zone[1] < zone[3]):
                raise ValueError(
                    f"SensorModel.dropouts: a zone is (x_min, y_min, x_max, y_max), got {zone!r}"
                )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields (the dropout zones as lists), as a run record's header keeps them."""
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        data["dropouts"] = [list(zone) for zone in self.dropouts]
        return data

    def scaled(self, scale: float) -> SensorModel:
        """These sensors with every error (jitter, smooth field, bias, deviation) multiplied by `scale`."""
        return replace(
            self,
            position_noise=self.position_noise * scale,
            position_bias=self.position_bias * scale,
            heading_noise=self.heading_noise * scale,
            heading_bias=self.heading_bias * scale,
            heading_deviation=self.heading_deviation * scale,
        )

    def sees(self, x: float, y: float) -> bool:
        """Whether the positioning system sees a robot at (x, y), in m (outside every dropout zone)."""
        return not any(x0 <= x <= x1 and y0 <= y <= y1 for x0, y0, x1, y1 in self.dropouts)


X80_PHYSICS = RobotPhysics(
    geometry=X80PRO,
    radius_error_right=0.0855 / 0.0825 - 1.0 + 0.001,
    radius_error_left=0.0855 / 0.0825 - 1.0 - 0.001,
    wheelbase_error=0.287 / 0.28 - 1.0,
    caster_load_share=0.30,
    load_imbalance=0.08,
    com_offset=-0.04,
    motor_time_constant=0.05,
    max_wheel_acceleration=25.0,
    encoder_counts=756,
    timer_resolution=0.001,
    wheel_width=0.035,  # not in the seed: the X80Pro's rubber tyres, about 3.5 cm wide
)
"""The simulated X80Pro.

The team's nominal geometry (r = 0.0825 m, b = 0.28 m) is not the robot's:
its unloaded wheels have the radius Dr Robot's own driver assumes (0.0855 m),
+/- 0.1 % between right and left (E_d = 1.002 on a rigid floor), and its wheelbase is that driver's 0.287 m.
Its battery sits towards the right wheel.
"""

SENSORS = SensorModel(
    position_noise=0.003,
    position_bias=0.01,
    position_bias_length=1.0,
    position_rate=16.0,
    position_latency=0.1,
    heading_noise=math.radians(0.3),
    heading_bias=math.radians(0.7),
    heading_deviation=math.radians(1.0),
    heading_rate=75.0,
)
"""Marvelmind and HMC5883L.

Position: +/-2 cm (2 sigma) of smooth, position-dependent error plus 3 mm of
jitter, 16 Hz, 100 ms latency. Heading: +/-2 deg in all, mostly a constant
bias and a deviation curve (calibration residuals), plus 0.3 deg of noise.
"""

WHITE_SENSORS = replace(
    SENSORS,
    position_noise=0.02,
    position_bias=0.0,
    heading_noise=math.radians(2.0),
    heading_bias=0.0,
    heading_deviation=0.0,
)
"""The thesis's +/-2 cm and +/-2 deg read pessimistically, as one standard deviation of
independent (white) readings, at the same rates and latency: no bias, no smooth field."""

DROPOUT_SENSORS = replace(SENSORS, dropouts=((1.7, 0.4, 2.3, 2.6),))
"""The thesis sensors, blind over 2 m of the thesis path (x = 2 m, y from 0.5 to 2.5 m: waypoints 5 to 9)."""

SENSOR_MODELS: Mapping[str, SensorModel] = MappingProxyType(
    {"thesis": SENSORS, "white": WHITE_SENSORS, "dropouts": DROPOUT_SENSORS}
)
"""The simulated positioning system and compass, by name (`rlsdrive compare --sensors`)."""


WONG = "J. Y. Wong, Theory of Ground Vehicles, 4th ed., Wiley, 2008"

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
        soil=DRY_SAND,
        sources=f"soil: {DRY_SAND.source}; rolling_resistance: the tyre's own losses, the soil's compaction "
        "resistance (Bekker) comes on top; turn scrub assumed, below the soil's shear strength",
    ),
}

CALIBRATED_FIELDS = ("turn_resistance", "compression_stiffness")
"""The two knobs per floor that `rlsdrive sim calibrate` fits to the seed's open-loop errors:
how much a turn scrubs, and how far the wheels sink into the floor."""


def load_calibration() -> dict[str, Any]:
    """The stored calibration (``rlsdrive/sim/calibration.json``), or {} if absent."""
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
    """A preset by name (or a floor as is); unknown names raise `ValueError`."""
    if isinstance(surface, Surface | ZonedSurface):
        return surface
    presets = surfaces()
    try:
        return presets[surface]
    except KeyError:
        raise ValueError(f"unknown surface {surface!r}; choose from {', '.join(presets)}") from None


def get_uniform_surface(surface: str | Surface) -> Surface:
    """A uniform surface preset by name; a banded floor raises `ValueError`."""
    floor = get_surface(surface)
    if not isinstance(floor, Surface):
        raise ValueError(f"{floor.name!r} is not a uniform surface")
    return floor
