"""How each method is shown: its one-line description and its colour in every figure.

The presets keep the descriptions and colours the comparison has always
shown; a composition no preset names is described from its parts and takes
a colour of its own from the palette below, the same in every figure.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping
from types import MappingProxyType

from rlsdrive.run.methods import Method

__all__ = ["PRESET_STYLES", "colour", "description"]

PRESET_STYLES: Mapping[str, tuple[str, str]] = MappingProxyType(
    {
        "open-loop": ("the series C_vit played blind, nominal model", "tab:red"),
        "umbmark": (
            "open loop with a UMBmark calibration (Borenstein and Feng's: E_d, E_b, mean diameter kept)",
            "tab:orange",
        ),
        "feedback": ("legs re-planned from the measured pose, nominal model", "tab:green"),
        "rls": ("feedback with the thesis's RLS on measured speeds", "tab:blue"),
        "rls-robust": (
            "feedback with the robust RLS (information-weighted, bounded, projected)",
            "tab:purple",
        ),
        "rls-increments": ("feedback with the appended paper's RLS on pose increments", "tab:brown"),
        "umbmark-scaled": (
            "open loop with the UMBmark correction and the legs' measured scale (static, complete)",
            "tab:olive",
        ),
        "umbmark-feedback": (
            "feedback with the full static calibration (umbmark-scaled's model, legs re-planned)",
            "tab:cyan",
        ),
        "rls-umbmark": (
            "rls starting from the full static calibration instead of the nominal model",
            "tab:pink",
        ),
        "rls-robust-umbmark": ("rls-robust starting from the full static calibration", "tab:gray"),
        "ekf-joint": (
            "feedback with alpha..psi estimated as states of the pose filter (encoders needed)",
            "black",
        ),
        "pursuit": (
            "continuous tracking: regulated pure pursuit, wheel speeds from the nominal model",
            "darkgreen",
        ),
        "pursuit-rls": (
            "regulated pure pursuit, wheel speeds from the thesis's RLS (updated per window)",
            "navy",
        ),
        "pursuit-rls-robust": (
            "regulated pure pursuit, wheel speeds from the robust RLS (updated per window)",
            "indigo",
        ),
        "pursuit-ekf-joint": (
            "regulated pure pursuit, wheel speeds and pose from the joint Kalman filter",
            "darkgoldenrod",
        ),
        "mpc": (
            "continuous tracking: model-predictive control, its prediction through the nominal model",
            "limegreen",
        ),
        "mpc-rls": ("model-predictive tracking through the thesis's RLS (updated per window)", "royalblue"),
        "mpc-rls-robust": (
            "model-predictive tracking through the robust RLS (updated per window)",
            "darkviolet",
        ),
        "mpc-ekf-joint": ("model-predictive tracking, its model and pose from the joint filter", "peru"),
    }
)
"""Each preset's description and matplotlib colour, by name."""

_PALETTE = ("teal", "crimson", "slateblue", "chocolate", "seagreen", "orchid", "steelblue", "sienna")
"""Colours no preset uses, for the compositions."""


def description(method: Method) -> str:
    """Return one line describing `method` (its preset's, or composed from its parts)."""
    style = PRESET_STYLES.get(method.name)
    if style is not None:
        return style[0]
    start = "" if method.start.value == "nominal" else f", starting from the {method.start} calibration"
    return f"{method.controller.description}; estimator: {method.estimator.description}{start}"


def colour(method: Method) -> str:
    """Return `method`'s colour in every figure (a composition's fixed by its name)."""
    style = PRESET_STYLES.get(method.name)
    if style is not None:
        return style[1]
    return _PALETTE[zlib.crc32(method.name.encode()) % len(_PALETTE)]
