"""The plant compiled: the reference's own step, run by numba for campaigns.

`CompiledPlant` is a `Plant` whose integration loops (`hold`,
`hold_slices`, `stop`) run in machine code (`step`, for a fake device
driven in real time, stays in Python). Nothing of the physics is written here: the
loops below call `rlsdrive.sim.step.advance` and the functions it calls
(the tyre, the soil table, the floor's waves, the arc), which numba compiles
from their Python source, unchanged. Only the state, the robot's and the
floors' constants cross the boundary, as flat float arrays (numba unboxes a
named tuple in microseconds, an array in a fraction of one); `rlsdrive.sim.packing`
lays them out, in functions that run as they are in Python too.

`rlsdrive.jit` compiles them (and stands in for the three constructs numba
cannot compile) and caches the machine code on disk, keyed by the source of
every module the step reads: the first plant of a new version compiles for
about ten seconds, the next processes load it in about one.
`tests/sim/test_compiled.py` holds it equal to `Plant` within 1e-9 along
whole runs; `benchmarks/bench_simulation.py` times both.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from functools import cache
from pathlib import Path
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from rlsdrive import dither, jit, kinematics
from rlsdrive.datatypes import Pose, WheelSpeeds
from rlsdrive.dither import DitherState, dither_counts, dither_slices
from rlsdrive.kinematics import arc_from_heading
from rlsdrive.sim import floor as floor_module
from rlsdrive.sim import packing, soil, tyre
from rlsdrive.sim import step as step_module
from rlsdrive.sim import surface as surface_module
from rlsdrive.sim.floor import FloorField, wave_sum
from rlsdrive.sim.packing import (
    STATE_SIZE,
    chassis_from,
    ground_from,
    pack_state,
    packed_constants,
    unpack_state,
)
from rlsdrive.sim.plant import Plant
from rlsdrive.sim.robot_physics import RobotPhysics
from rlsdrive.sim.step import MAX_SETTLE, Chassis, Ground, PlantState, advance, is_at_rest, quantised, ticks
from rlsdrive.sim.surface import Floor, band_index

__all__ = ["CompiledPlant", "cache_directory"]

Array = npt.NDArray[np.float64]

_SOURCES = (dither, kinematics, floor_module, packing, soil, step_module, surface_module, tyre)
"""The modules the kernels are compiled from (besides this one, and `rlsdrive.jit`'s own)."""


def _drive(
    values: Array,
    time: float,
    chassis_values: Array,
    grounds: Array,
    tables: Array,
    band: float,
    waves: Array,
    wave_scale: float,
    slices: Array,
    board: Array,
    step: float,
    log: Array,
    count: int,
) -> tuple[Array, int, float]:
    """`Plant.hold_slices` on packed values: each row (right, left in rad/s, duration in s) of `slices`
    held in turn, quantised as the board does (`board`: the speed quantum in rad/s, the top speed,
    the timer tick in s), in steps of at most `step`. The new state goes into `values`, each step's
    (time, x, y, theta) into `log`'s columns after its first `count`. Returns the log (a larger copy
    when it had no room), its new count and the time."""
    quantum, top, tick = board[0], board[1], board[2]
    steps = 0
    for k in range(len(slices)):
        steps += math.ceil(ticks(slices[k, 2], tick) / step) + 1
    log = _room(log, count, steps)
    state, chassis, bands, current, ground = _begin(values, chassis_values, grounds, tables, band)
    for k in range(len(slices)):
        right, left = quantised(slices[k, 0], quantum, top), quantised(slices[k, 1], quantum, top)
        remaining = ticks(slices[k, 2], tick)
        while remaining > 1e-12:
            dt = min(step, remaining)
            i = band_index(state.x, band, bands)
            if i != current:  # onto another band
                current, ground = i, ground_from(grounds[i], tables[i])
            state = advance(state, chassis, ground, waves, wave_scale, right, left, dt)
            time += dt
            log[0, count], log[1, count], log[2, count], log[3, count] = time, state.x, state.y, state.theta
            count += 1
            remaining -= dt
    pack_state(state, values)
    return log, count, time


def _hold_dithered(
    values: Array,
    time: float,
    chassis_values: Array,
    grounds: Array,
    tables: Array,
    band: float,
    waves: Array,
    wave_scale: float,
    dither: Array,
    tick_count: int,
    per_slice: int,
    board: Array,
    step: float,
    log: Array,
    count: int,
) -> tuple[Array, int, float]:
    """`Plant.hold_dithered` on packed values: `_drive` of the `dither_slices` (`dither` carried on in
    place)."""
    slices = dither_slices(dither, tick_count, per_slice, board[0], board[2])
    return _drive(
        values,
        time,
        chassis_values,
        grounds,
        tables,
        band,
        waves,
        wave_scale,
        slices,
        board,
        step,
        log,
        count,
    )


def _settle(
    values: Array,
    time: float,
    chassis_values: Array,
    grounds: Array,
    tables: Array,
    band: float,
    waves: Array,
    wave_scale: float,
    step: float,
    log: Array,
    count: int,
) -> tuple[Array, int, float, bool]:
    """`Plant.stop` on packed values: zero commanded until at rest. Returns the log, its count and the
    time (as `_drive`), and whether it came to rest within `MAX_SETTLE` s."""
    log = _room(log, count, math.ceil(MAX_SETTLE / step) + 2)
    state, chassis, bands, current, ground = _begin(values, chassis_values, grounds, tables, band)
    elapsed = 0.0
    settled = True
    while not is_at_rest(state):
        i = band_index(state.x, band, bands)
        if i != current:  # onto another band
            current, ground = i, ground_from(grounds[i], tables[i])
        state = advance(state, chassis, ground, waves, wave_scale, 0.0, 0.0, step)
        time += step
        log[0, count], log[1, count], log[2, count], log[3, count] = time, state.x, state.y, state.theta
        count += 1
        elapsed += step
        if elapsed > MAX_SETTLE:
            settled = False
            break
    pack_state(state, values)
    return log, count, time, settled


def _begin(
    values: Array, chassis_values: Array, grounds: Array, tables: Array, band: float
) -> tuple[PlantState, Chassis, int, int, Ground]:
    """Start a loop: the state, the chassis, how many bands, the band under the robot and its ground."""
    state = unpack_state(values)
    bands = len(grounds)
    current = band_index(state.x, band, bands)
    return state, chassis_from(chassis_values), bands, current, ground_from(grounds[current], tables[current])


def _room(log: Array, count: int, more: int) -> Array:
    """`log`, or a copy twice as large as needed when its columns after `count` are fewer than `more`
    (its times past the count infinite, as the log's are kept)."""
    if count + more <= log.shape[1]:
        return log
    larger = np.empty((4, 2 * (count + more)))
    larger[:, :count] = log[:, :count]
    larger[0, count:] = math.inf
    return larger


_SHARED: tuple[Callable[..., Any], ...] = (
    advance,
    _drive,
    dither_slices,
    dither_counts,
    is_at_rest,
    step_module.motor_step,
    step_module._motors,
    step_module._floor_under_wheels,
    step_module._rolling_resistances,
    step_module._limits_and_slips,
    step_module._arc,
    step_module._sliding_split,
    step_module._side_limit,
    step_module._sign,
    wave_sum,
    band_index,
    arc_from_heading,
    soil.bulldozing,
    soil.table_slip,
    quantised,
    ticks,
    tyre.dugoff_slip,
    tyre.wheel_step,
    tyre.skid_step,
    tyre.skid_slip,
    tyre.skid_force,
    tyre._opposite,
    unpack_state,
    pack_state,
    chassis_from,
    ground_from,
    _begin,
    _room,
)


_INLINE: tuple[Callable[..., Any], ...] = (
    advance,
    step_module._motors,
    step_module._floor_under_wheels,
    step_module._rolling_resistances,
    step_module._limits_and_slips,
    step_module._arc,
)
"""Inlined into their callers: the step, and the parts of it that pass its constants on."""


def cache_directory() -> Path:
    """Where the loops' machine code is kept (`rlsdrive.jit.cache_directory`)."""
    return jit.cache_directory("plant", (*_SOURCES, sys.modules[__name__]))


@cache
def _signatures() -> dict[str, tuple[Callable[..., Any], Any]]:
    """Return each loop and its numba signature; numba is imported here, not with this module."""
    from numba import types as t

    # The step inlined into the loops: passing its state and constants through a call costs more
    # than its arithmetic (2x the speed on the thesis path); the rest compiled as functions.
    jit.share(_SHARED, inline=_INLINE)
    vector, matrix, cube = t.float64[::1], t.float64[:, ::1], t.float64[:, :, ::1]
    floors = (vector, t.float64, vector, matrix, cube, t.float64, matrix, t.float64)  # values .. wave_scale
    driving = t.Tuple((matrix, t.int64, t.float64))  # type: ignore[no-untyped-call]  # log, count, time
    drive = driving(*floors, matrix, vector, t.float64, matrix, t.int64)
    dithered = driving(*floors, vector, t.int64, t.int64, vector, t.float64, matrix, t.int64)
    settle = t.Tuple((matrix, t.int64, t.float64, t.boolean))(*floors, t.float64, matrix, t.int64)  # type: ignore[no-untyped-call]
    return {
        "drive": (_drive, drive),
        "hold_dithered": (_hold_dithered, dithered),
        "settle": (_settle, settle),
    }


@cache
def _kernel(name: str) -> Callable[..., Any]:
    """Compile (or load) one loop, once per process, when a plant first needs it: a run that never
    holds its wheels dithered (turn-and-go) never compiles that loop."""
    function, signature = _signatures()[name]
    return cast(Callable[..., Any], jit.compile_kernel(function, signature, cache_directory()))


class CompiledPlant(Plant):
    """`Plant`, its integration loops compiled (module docstring); the same results within round-off.

    Parameters are `Plant`'s.
    """

    def __init__(
        self,
        physics: RobotPhysics,
        surface: Floor,
        floor: FloorField | None,
        start: Pose,
        step: float = 0.005,
    ) -> None:
        self._values = np.zeros(STATE_SIZE)
        self._unpacked: PlantState | None = None  # `_values` as a PlantState, once asked for
        self._columns = np.empty((4, 4096))  # the log: time, x, y, theta, one column a step
        self._columns[:, 0] = (0.0, start.x, start.y, start.theta)
        self._count = 1
        super().__init__(physics, surface, floor, start, step)
        self._chassis_values, self._ground_values, self._tables, self._board = packed_constants(
            physics, surface
        )
        self._wave_values = np.array(self._waves, dtype=float).reshape(-1, 3)
        self._columns[0, 1:] = math.inf  # `_logged_until` searches the whole row: sorted past the count

    @classmethod
    def prepare(cls) -> None:
        """Compile or load the loops in this process now: worker processes forked after it share them
        instead of each loading them again (about a second each)."""
        for name in _signatures():
            _kernel(name)

    @property
    def _state(self) -> PlantState:
        if self._unpacked is None:  # read once between two compiled calls
            self._unpacked = unpack_state(self._values.tolist())
        return self._unpacked

    @_state.setter
    def _state(self, state: PlantState) -> None:
        pack_state(state, self._values)
        self._unpacked = state

    def _column(self, index: int) -> Sequence[float]:
        return self._columns[index, : self._count].tolist()  # type: ignore[no-any-return]

    def _logged(self) -> int:
        return self._count

    def _logged_until(self, t: float) -> int:
        return int(self._columns[0].searchsorted(t, side="right"))

    def _entry(self, i: int) -> tuple[float, float, float, float]:
        t, x, y, theta = self._columns[:, i].tolist()
        return t, x, y, theta

    def _log(self) -> None:
        self._columns = _room(self._columns, self._count, 1)
        self._columns[:, self._count] = (self.time, self._values[0], self._values[1], self._values[2])
        self._count += 1

    def hold(self, wheels: WheelSpeeds, duration: float) -> None:
        """Command `wheels` (rad/s) for `duration` s (the board's timer resolution)."""
        self._run(np.array([[wheels.right, wheels.left, duration]]))

    def hold_slices(self, slices: Sequence[tuple[float, float, float]]) -> None:
        """`hold` each (right, left in rad/s, duration in s) of `slices` in turn, in one compiled call;
        refused, as `WheelSpeeds` refuses them, where a speed or duration is not finite."""
        values = np.array(slices, dtype=float).reshape(-1, 3)
        if not np.isfinite(values).all():
            raise ValueError(f"hold_slices: speeds (rad/s) and durations (s) must be finite, got {slices!r}")
        self._run(values)

    def hold_dithered(self, dither: DitherState, tick_count: int, per_slice: int) -> None:
        """`Plant.hold_dithered`, the slices made and held in one compiled call."""
        self._integrate(_kernel("hold_dithered"), dither, tick_count, per_slice)

    def _constants(self) -> tuple[Any, ...]:
        """Return what each kernel call takes first: the state, the time, the robot's and floor's values."""
        return (
            self._values,
            self.time,
            self._chassis_values,
            self._ground_values,
            self._tables,
            self._band,
            self._wave_values,
            self._wave_scale,
        )

    def _run(self, slices: Array) -> None:
        self._integrate(_kernel("drive"), slices)

    def _integrate(self, kernel: Callable[..., tuple[Array, int, float]], *arguments: Any) -> None:
        """Call a driving kernel with `arguments` between the constants and the board's and the log's."""
        self._unpacked = None
        self._columns, self._count, time = kernel(
            *self._constants(), *arguments, self._board, self._step, self._columns, self._count
        )
        self.time = time
        self._unpacked = None  # the kernel runs without the GIL: a reader may have cached the old state

    def stop(self) -> None:
        """Command zero and integrate until both wheels are at rest."""
        self._unpacked = None
        self._columns, self._count, time, settled = _kernel("settle")(
            *self._constants(), self._step, self._columns, self._count
        )
        self.time = time
        self._unpacked = None  # as in `_run`
        if not settled:
            raise RuntimeError(f"the simulated wheels did not stop within {MAX_SETTLE:g} s")
