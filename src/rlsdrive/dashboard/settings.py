"""What the page may ask for, checked before anything starts: a one-line refusal otherwise."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rlsdrive.checks import MAX_SEED
from rlsdrive.dashboard.targets import RunRequest
from rlsdrive.paths import PathFileError, WaypointPath, builtin_paths, parse_path
from rlsdrive.run.methods import Method

__all__ = ["MAX_UPLOADS", "RefusedError", "Uploads", "run_request"]

MAX_UPLOADS = 32
"""Uploaded paths kept at most (the oldest is forgotten first)."""


class RefusedError(ValueError):
    """A request the dashboard will not carry out; the message says why, in one line."""


class Uploads:
    """Path files uploaded from the page, each checked as `rlsdrive --path FILE` checks it."""

    def __init__(self) -> None:
        self._paths: dict[str, WaypointPath] = {}
        self._count = 0

    def add(self, name: str, data: bytes) -> tuple[str, WaypointPath]:
        """Parse an upload named `name`: its key for `run_request`, and the path; refused as the CLI."""
        if not name or "/" in name or "\\" in name or len(name) > 255:
            raise RefusedError(f"the file name {name[:40]!r} is not a plain file name")
        try:
            path = parse_path(data, name)
        except PathFileError as error:
            raise RefusedError(str(error)) from None
        self._count += 1
        key = f"upload-{self._count}:{name}"
        self._paths[key] = path
        while len(self._paths) > MAX_UPLOADS:
            del self._paths[next(iter(self._paths))]
        return key, path

    def get(self, key: str) -> WaypointPath | None:
        return self._paths.get(key)


def _choice(data: Mapping[str, Any], field: str, choices: tuple[str, ...]) -> str:
    value = data.get(field)
    if not isinstance(value, str) or value not in choices:
        raise RefusedError(f"{field}: {str(value)[:40]!r} is not one of {', '.join(choices)}")
    return value


def run_request(
    data: Mapping[str, Any], methods: tuple[Method, ...], floors: tuple[str, ...], uploads: Uploads
) -> RunRequest:
    """Check a start message's settings against what this target offers: method, floor,
    path (built-in name or an upload's key), seed (a whole number in [0, 2^63 - 1])."""
    method = Method.parse(_choice(data, "method", tuple(str(m) for m in methods)))
    floor = _choice(data, "floor", floors)
    name = data.get("path")
    builtin = builtin_paths()
    path = builtin.get(name) if isinstance(name, str) else None
    path = path or (uploads.get(name) if isinstance(name, str) else None)
    if path is None:
        raise RefusedError(
            f"path: {str(name)[:40]!r} is neither a built-in path ({', '.join(builtin)}) nor an upload"
        )
    seed = data.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        raise RefusedError(f"seed: expected a whole number in [0, {MAX_SEED}], got {str(seed)[:40]!r}")
    return RunRequest(method, floor, path, seed)
