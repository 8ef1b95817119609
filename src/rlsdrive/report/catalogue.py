"""What can be chosen, as the CLI lists it: the methods (presets and parts) and the built-in paths."""

from __future__ import annotations

import math

from rlsdrive.paths import builtin_paths
from rlsdrive.report.styles import description
from rlsdrive.run.methods import CONTROLLERS, ESTIMATORS, PRESETS, Start

__all__ = ["methods_lines", "paths_lines"]

_STARTS = {
    Start.NOMINAL: "the nominal model (alpha..psi = 1)",
    Start.UMBMARK: "a UMBmark calibration on the simulator first (E_d, E_b)",
    Start.UMBMARK_SCALED: "the same, with the legs' measured scale on alpha and beta",
}


def methods_lines() -> list[str]:
    """Return the presets with their parts, then each part, then how to compose a method."""
    width = max(len(name) for name in PRESETS)
    lines = [f"{'preset':<{width}}  {'controller':<10} {'estimator':<14} {'start':<14} description"]
    for name, method in PRESETS.items():
        lines.append(
            f"{name:<{width}}  {method.controller.name:<10} {method.estimator.name:<14} "
            f"{method.start!s:<14} {description(method)}"
        )
    lines += ["", "controllers:"]
    lines += [f"  {part.name:<14} {part.description}" for part in CONTROLLERS.values()]
    lines += ["estimators:"]
    lines += [f"  {part.name:<14} {part.description}" for part in ESTIMATORS.values()]
    lines += ["starts:"]
    lines += [f"  {start!s:<14} {_STARTS[start]}" for start in Start]
    lines += [
        "",
        "compose any other as controller+estimator+start (--method pursuit+rls-increments+umbmark-scaled),",
        "or run --controller pursuit --estimator rls-increments --start umbmark-scaled",
    ]
    return lines


def paths_lines() -> list[str]:
    """Return each built-in path: its name, waypoints, length and start heading."""
    lines = [f"{'path':<14} {'waypoints':>9} {'length [m]':>11} {'start heading [deg]':>20}"]
    for name, path in builtin_paths().items():
        heading = math.degrees(path.start_heading)
        lines.append(f"{name:<14} {len(path.waypoints):>9} {path.length:>11.2f} {heading:>20.1f}")
    lines.append("or your own, wherever a path is taken: a .csv or .toml file (format: rlsdrive.paths.files)")
    return lines
