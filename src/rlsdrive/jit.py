"""Compiling the package's own Python with numba: the same functions, interpreted or compiled.

A function listed with `share` runs as it is in Python and, called from a
compiled kernel, is compiled from the same source. Where numba cannot
compile a construct those functions use, a substitute stands in, compiled:
`wrap_angle`'s check of a non-finite angle raises with a fixed message,
`math.fmod` is numpy's `fmod` (both C's fmod, which is exact), and
`bisect.bisect_left` on a table is numpy's `searchsorted` (side ``left``: the
same index). `compile_kernel` compiles a
kernel for one signature, with its machine code cached on disk in a directory
named by a digest of the source of every module the kernel reads (numba
alone watches only the kernel's own file, and would keep a stale kernel after
a change to a function it calls; this module's own source is in every
digest): under ``$NUMBA_CACHE_DIR``, else ``$XDG_CACHE_HOME/rlsdrive`` or
``~/.cache/rlsdrive``; not cached where that cannot be written. numba is
imported by these functions, never with this module.
"""

from __future__ import annotations

import hashlib
import math
import os
import sys
import warnings
from bisect import bisect_left
from collections.abc import Callable, Iterable
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any

from rlsdrive import angles
from rlsdrive.angles import wrap_angle, wrap_finite

__all__ = ["cache_directory", "compile_kernel", "share"]

_SHARED: set[Callable[..., Any]] = set()


def share(functions: Iterable[Callable[..., Any]], inline: Iterable[Callable[..., Any]] = ()) -> None:
    """Make `functions` callable from compiled kernels (compiled from their own source, once per
    process); those in `inline` are inlined into their callers."""
    from numba.extending import register_jitable

    _substitutes()
    inlined = set(inline)
    for function in functions:
        if function not in _SHARED:
            register_jitable(inline="always" if function in inlined else "never")(function)
            _SHARED.add(function)


@cache
def _substitutes() -> None:
    """Register the compiled stand-ins (module docstring), once per process."""
    import numpy as np
    from numba.extending import overload

    @overload(wrap_angle)
    def _wrap_angle(angle: float) -> Callable[[float], float]:
        def checked(angle: float) -> float:
            if not math.isfinite(angle):
                raise ValueError("angle must be finite")
            return wrap_finite(angle)

        return checked

    @overload(math.fmod)
    def _fmod(a: float, b: float) -> Callable[[float, float], float]:
        def remainder(a: float, b: float) -> float:
            return float(np.fmod(a, b))

        return remainder

    @overload(bisect_left)
    def _bisect_left(table: Any, value: float) -> Callable[[Any, float], int]:
        def search(table: Any, value: float) -> int:
            return int(np.searchsorted(table, value, side="left"))

        return search

    from numba.extending import register_jitable

    register_jitable(wrap_finite)


def cache_directory(tag: str, modules: Iterable[ModuleType]) -> Path:
    """Where a kernel made of `modules` keeps its machine code: by `tag` and a digest of their source
    and of this module's and `rlsdrive.angles`' (the stand-ins every kernel is compiled with)."""
    digest = hashlib.sha256()
    for module in (sys.modules[__name__], angles, *modules):
        digest.update(Path(str(module.__file__)).read_bytes())
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "rlsdrive"
    )
    return Path(base) / f"{tag}-{digest.hexdigest()[:16]}"


def compile_kernel(function: Callable[..., Any], signature: Any, directory: Path) -> Any:
    """`function` compiled by numba for `signature` (a numba signature), cached in `directory`; not
    cached where that directory cannot be written (numba would fall back to a cache beside the
    source, which does not see a change to the functions it calls)."""
    import numba
    from numba.core import config
    from numba.core.errors import NumbaIRAssumptionWarning

    try:
        directory.mkdir(parents=True, exist_ok=True)
        cached = os.access(directory, os.W_OK)
    except OSError:
        cached = False
    kept = config.CACHE_DIR  # type: ignore[attr-defined]
    config.CACHE_DIR = str(directory)  # type: ignore[attr-defined]
    try:
        with warnings.catch_warnings():
            # numba's inliner trips its own pedantic scope check on inlined functions (harmless)
            warnings.simplefilter("ignore", NumbaIRAssumptionWarning)
            return numba.njit(signature, cache=cached, nogil=True)(function)
    finally:
        config.CACHE_DIR = kept  # type: ignore[attr-defined]
