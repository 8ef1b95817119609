"""The run record: everything one navigation run commanded and measured, and its file.

`types` holds the values (header, waypoint, segment, track, floor resistance), `codec` the JSON Lines
format, `run_record` the whole record that is saved and loaded, `journal` the record written as a
run goes.

File format (JSON Lines, one JSON object per line, UTF-8)
---------------------------------------------------------
Line 1, ``{"type": "header", "schema": 1, ...}``: method, path (name, waypoints
in m, start heading in rad), its composition (``controller``, ``estimator``,
``start``, ``localizer``), geometry (``wheel_separation``, ``wheelbase`` before
issue 27), experiment config (nested by component), initial parameters,
surface and seed (null on hardware), the floor's rolling resistance
(``floor_resistance``: ``{"values": [c_rr, ...], "band_m": b}``, bands of
width b across x, or one value with ``band_m`` null; null when unknown),
start time (ISO 8601) and free metadata.

Then, in time order:

``{"type": "waypoint", "index": i, "time": t, "measured": P, "true": P|null}``
    The pose at waypoint i (i = 0 is the start), P = ``{"x", "y", "theta"}``
    in m, m, rad; ``true`` only where a truth source exists (simulation).
``{"type": "segment", ...}``
    One driven rotation or translation: ``index``, ``kind``, ``target``,
    ``wanted`` (``linear`` m/s, ``angular`` rad/s, ``duration`` s),
    ``command`` (``right``, ``left`` rad/s, ``duration`` s), ``t_start`` and
    ``t_end`` (s, the runner's clock), ``before``/``after`` measured poses,
    ``true_before``/``true_after`` (or null), ``measured_velocity``,
    ``update`` (``"applied"``, ``"applied: change detected"``,
    ``"rejected: <reason>"``, ``"skipped: <reason>"``, ``"none"``,
    ``"joint"``, or one per channel, ``"linear applied; angular rejected:
    outlier"``; read as an `UpdateOutcome`), ``estimate`` (alpha, beta,
    gamma, psi after the update, or null), ``fallback`` (true when the navigator
    refused implausible parameters and planned with the last good ones) and
    ``true_params`` (the parameters the robot really had at the segment's
    end, where a truth source knows them, else null).
    A tracking window's segment also holds its control ticks, one entry per
    tick in each of: ``track``, ``[t, x, y, theta]`` (s, m, m, rad; the
    localizer's pose) followed by the true pose's three numbers where a truth
    source exists; ``rotating``, true where the tracker turned on the spot;
    and, for a tracker with a lookahead point (pursuit's carrot),
    ``lookahead``, ``[x, y]`` in m or null. Records written before the
    trackers' state was recorded have ``track`` alone.

``{"type": "end", "reason": r}``
    Last line, where present: how the run ended (``completed``, or the
    error that stopped it).

Floats are written with Python's shortest round-trip repr, so a record that is
saved and loaded again compares equal to the original.

A record is read strictly: every number must be a JSON number within a
float's range (a bool, a string or an integer of 400 digits is refused by its
field's name), a seed a whole number in [0, 2^63 - 1], and every waypoint line
one of the header's path, recorded once; a segment's target is a waypoint of
the path.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rlsdrive.lazy import exports

if TYPE_CHECKING:
    from rlsdrive.run.record.codec import SCHEMA as SCHEMA
    from rlsdrive.run.record.codec import as_line as as_line
    from rlsdrive.run.record.codec import pose_line as pose_line
    from rlsdrive.run.record.journal import RecordJournal as RecordJournal
    from rlsdrive.run.record.journal import ending as ending
    from rlsdrive.run.record.run_record import RunRecord as RunRecord
    from rlsdrive.run.record.types import FloorResistance as FloorResistance
    from rlsdrive.run.record.types import RecordFormatError as RecordFormatError
    from rlsdrive.run.record.types import RunHeader as RunHeader
    from rlsdrive.run.record.types import RunListener as RunListener
    from rlsdrive.run.record.types import SegmentRecord as SegmentRecord
    from rlsdrive.run.record.types import TrackSample as TrackSample
    from rlsdrive.run.record.types import WaypointRecord as WaypointRecord

__all__, __getattr__, __dir__ = exports(__name__, __file__)
