"""A damaged kernel cache is rebuilt, never trusted.

Every damage (an index or a data file emptied, truncated or garbled: what a
kill or a full disk mid-write leaves) on a small kernel compiled by
`jit.compile_kernel`, in a process of its own; then the compiled plant's own
cache files damaged, and a real simulated command that still succeeds with the
same result.
"""

from __future__ import annotations

import hashlib
import os
import random
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

_GARBAGE = bytes(random.Random(26).randrange(256) for _ in range(3000))

_DAMAGE = {
    "empty": lambda data: b"",
    "truncated": lambda data: data[: len(data) // 2],
    "garbage": lambda data: _GARBAGE,
}

_SMALL = textwrap.dedent(
    """
    import sys
    from pathlib import Path

    from rlsdrive import jit


    def small(x):
        return 2.0 * x + 1.0


    if __name__ == "__main__":
        kernel = jit.compile_kernel(small, "float64(float64)", Path(sys.argv[1]))
        print(kernel(20.0))
    """
)


def _small(folder: Path, cache: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(folder / "small_kernel.py"), str(cache)],
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.fixture(scope="module")
def small_cache(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The small kernel's module and a cache of it, compiled once."""
    folder = tmp_path_factory.mktemp("small")
    (folder / "small_kernel.py").write_text(_SMALL)
    done = _small(folder, folder / "cache")
    assert done.returncode == 0 and done.stdout == "41.0\n" and done.stderr == "", done.stderr
    return folder, folder / "cache"


@pytest.mark.parametrize("damage", list(_DAMAGE))
@pytest.mark.parametrize("suffix", [".nbi", ".nbc"], ids=["index", "data"])
def test_a_damaged_cache_file_is_dropped_and_the_kernel_compiled_again(
    small_cache: tuple[Path, Path], tmp_path: Path, suffix: str, damage: str
) -> None:
    folder, pristine = small_cache
    cache = tmp_path / "cache"
    shutil.copytree(pristine, cache)
    (file,) = cache.rglob(f"small_kernel.small-*{suffix}")
    file.write_bytes(_DAMAGE[damage](file.read_bytes()))
    done = _small(folder, cache)
    assert done.returncode == 0 and done.stdout == "41.0\n", done.stderr
    assert done.stderr.count("KernelCacheWarning: the cached machine code of small in ") == 1
    assert "): dropped, and compiled again" in done.stderr and "Traceback" not in done.stderr
    if (suffix, damage) == (".nbi", "garbage"):
        again = _small(folder, cache)  # rebuilt: it loads, silently
        assert again.returncode == 0 and again.stdout == "41.0\n" and again.stderr == ""


def test_an_undamaged_cache_is_loaded_silently(small_cache: tuple[Path, Path]) -> None:
    """The control: the same kernel, its cache whole, says nothing."""
    folder, cache = small_cache
    done = _small(folder, cache)
    assert done.returncode == 0 and done.stdout == "41.0\n" and done.stderr == ""


def _run(cache_root: Path, out: Path) -> subprocess.CompletedProcess[str]:
    """`rlsdrive run` on the compiled plant, its kernels cached under `cache_root` (this test's own)."""
    command = [sys.executable, "-m", "rlsdrive.cli", "run", "--plant", "compiled", "--method", "rls"]
    return subprocess.run(
        [*command, "--seed", "3", "--out", str(out)],
        env={**os.environ, "NUMBA_CACHE_DIR": str(cache_root)},
        capture_output=True,
        text=True,
        timeout=900,
    )


def _trace(out: Path) -> list[str]:
    """The record but its header (which holds the time the run started)."""
    return (out / "record.jsonl").read_text().splitlines()[1:]


def test_a_damaged_plant_cache_is_compiled_again_with_the_same_result(tmp_path: Path) -> None:
    """The plant's own cache, one kernel's index garbled (the others' damages are the small kernel's
    above): the run succeeds, one line, and gives the record of an undamaged cache."""
    from rlsdrive.sim import compiled

    # numba's folder for this source folder (its `_UserProvidedCacheLocator`): other checkouts share
    # the digest of the sources, not that folder.
    source = os.path.dirname(os.path.abspath(compiled.__file__))
    numba_folder = f"{os.path.basename(source)}_{hashlib.sha1(source.encode()).hexdigest()}"
    suites = compiled.cache_directory() / numba_folder
    root = tmp_path / "cache"
    mine = root / compiled.cache_directory().name / numba_folder
    if suites.is_dir() and len(list(suites.glob("*.nbc"))) == 3:
        shutil.copytree(suites, mine)  # the suite's own, copied (never touched): no compiling twice
    reference = _run(root, tmp_path / "reference")  # compiles into ours if there was none to copy
    assert reference.returncode == 0 and reference.stderr == "", reference.stderr
    (index,) = mine.rglob("compiled._settle-*.nbi")
    index.write_bytes(_GARBAGE)
    done = _run(root, tmp_path / "out")
    assert done.returncode == 0, done.stderr
    (line,) = done.stderr.splitlines()  # one line, no traceback
    assert line.startswith("rlsdrive: warning: the cached machine code of _settle in ")
    assert line.endswith("): dropped, and compiled again")
    assert _trace(tmp_path / "out") == _trace(tmp_path / "reference")


def test_a_first_compilation_is_announced_and_timed_a_cached_one_is_silent(tmp_path: Path) -> None:
    (tmp_path / "small_kernel.py").write_text(
        _SMALL.replace(
            "if __name__", "import logging\nlogging.basicConfig(level=logging.INFO)\n\nif __name__"
        )
    )
    first, again = (_small(tmp_path, tmp_path / "cache") for _ in range(2))
    assert first.stdout == again.stdout == "41.0\n"
    notes = [line for line in first.stderr.splitlines() if line.startswith("INFO:rlsdrive.jit:")]
    assert len(notes) == 2 and "compiling small with numba" in notes[0]
    assert re.fullmatch(r"INFO:rlsdrive\.jit:compiled small in \d+ s", notes[1])
    assert "rlsdrive.jit" not in again.stderr  # loaded from the cache: nothing to say
