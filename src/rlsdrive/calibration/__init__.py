"""UMBmark (Borenstein & Feng 1996): systematic odometry errors from two squares, pure.

`formulas`: the first-order correction from the end-position errors (the
formulas and their signs in its docstring); `exact`: the same measurements
solved without the approximation; `record`: the procedure's settings and the
record of its squares. The procedure that drives them is
`rlsdrive.studies.umbmark`.
"""

from rlsdrive.calibration.exact import leg_lengths, square_corners, umbmark_exact
from rlsdrive.calibration.formulas import UmbmarkResult, umbmark_correction
from rlsdrive.calibration.record import (
    CORRECTIONS,
    DIRECTIONS,
    MAX_UMBMARK_RUNS,
    UMBMARK_SIDES,
    Correction,
    SquareRun,
    UmbmarkRecord,
    UmbmarkSettings,
)

__all__ = [
    "CORRECTIONS",
    "DIRECTIONS",
    "MAX_UMBMARK_RUNS",
    "UMBMARK_SIDES",
    "Correction",
    "SquareRun",
    "UmbmarkRecord",
    "UmbmarkResult",
    "UmbmarkSettings",
    "leg_lengths",
    "square_corners",
    "umbmark_correction",
    "umbmark_exact",
]
