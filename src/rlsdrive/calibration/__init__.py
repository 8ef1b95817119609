"""UMBmark (Borenstein & Feng 1996): systematic odometry errors from two squares, pure.

`formulas`: the first-order correction from the end-position errors (the
formulas and their signs in its docstring); `exact`: the same measurements
solved without the approximation; `record`: the procedure's settings and the
record of its squares. The procedure that drives them is
`rlsdrive.studies.umbmark`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rlsdrive.lazy import exports

if TYPE_CHECKING:
    from rlsdrive.calibration.exact import leg_lengths as leg_lengths
    from rlsdrive.calibration.exact import square_corners as square_corners
    from rlsdrive.calibration.exact import umbmark_exact as umbmark_exact
    from rlsdrive.calibration.formulas import UmbmarkResult as UmbmarkResult
    from rlsdrive.calibration.formulas import umbmark_correction as umbmark_correction
    from rlsdrive.calibration.record import CORRECTIONS as CORRECTIONS
    from rlsdrive.calibration.record import DIRECTIONS as DIRECTIONS
    from rlsdrive.calibration.record import MAX_UMBMARK_RUNS as MAX_UMBMARK_RUNS
    from rlsdrive.calibration.record import UMBMARK_SIDES as UMBMARK_SIDES
    from rlsdrive.calibration.record import Correction as Correction
    from rlsdrive.calibration.record import SquareRun as SquareRun
    from rlsdrive.calibration.record import UmbmarkRecord as UmbmarkRecord
    from rlsdrive.calibration.record import UmbmarkSettings as UmbmarkSettings

__all__, __getattr__, __dir__ = exports(__name__, __file__)
