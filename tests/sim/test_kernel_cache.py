"""A damaged kernel cache is rebuilt, never trusted: the compiled plant's real cache files, emptied,
truncated or garbled, and a real simulated command that still succeeds with the same result."""

from __future__ import annotations

import os
import random
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

_KERNELS = ("_drive", "_hold_dithered", "_settle")


def _run(cache: Path, out: Path) -> subprocess.CompletedProcess[str]:
    """`rlsdrive run` on the compiled plant, its kernels cached under `cache` (this test's own)."""
    return subprocess.run(
        [sys.executable, "-m", "rlsdrive.cli", "run", "--method", "rls", "--seed", "3", "--out", str(out)],
        env={**os.environ, "NUMBA_CACHE_DIR": str(cache)},
        capture_output=True,
        text=True,
        timeout=900,
    )


def _trace(out: Path) -> list[str]:
    """The record but its header (which holds the time the run started)."""
    return (out / "record.jsonl").read_text().splitlines()[1:]


@pytest.fixture(scope="module")
def pristine(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[str]]:
    """A cache of the three kernels, compiled once, and the run it gave."""
    root = tmp_path_factory.mktemp("pristine")
    done = _run(root / "cache", root / "out")
    assert done.returncode == 0 and done.stderr == "", done.stderr
    return root / "cache", _trace(root / "out")


def _file(cache: Path, kernel: str, suffix: str) -> Path:
    (file,) = [f for f in cache.rglob(f"compiled.{kernel}-*{suffix}")]
    return file


_GARBAGE = bytes(random.Random(26).randrange(256) for _ in range(3000))

_DAMAGE = {
    "empty": lambda data: b"",
    "truncated": lambda data: data[: len(data) // 2],  # a kill or a full disk mid-write
    "garbage": lambda data: _GARBAGE,
}


@pytest.mark.parametrize(
    ("suffix", "damages"),
    [
        (".nbi", ("empty", "truncated", "garbage")),  # the index files
        (".nbc", ("garbage", "empty", "truncated")),  # the data files
    ],
)
def test_a_damaged_cache_is_compiled_again_with_the_same_result(
    pristine: tuple[Path, list[str]], tmp_path: Path, suffix: str, damages: tuple[str, ...]
) -> None:
    cache, expected = pristine
    shutil.copytree(cache, tmp_path / "cache")
    for kernel, damage in zip(_KERNELS, damages, strict=True):
        file = _file(tmp_path / "cache", kernel, suffix)
        file.write_bytes(_DAMAGE[damage](file.read_bytes()))
    done = _run(tmp_path / "cache", tmp_path / "out")
    assert done.returncode == 0, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 3, done.stderr  # one line per kernel, no traceback
    for kernel, line in zip(_KERNELS, lines, strict=True):
        assert line.startswith(f"rlsdrive: warning: the cached machine code of {kernel} in ")
        assert line.endswith("): dropped, and compiled again")
    assert _trace(tmp_path / "out") == expected
    again = _run(tmp_path / "cache", tmp_path / "again")  # the cache was rebuilt: it loads
    assert again.returncode == 0 and again.stderr == ""
    assert _trace(tmp_path / "again") == expected
