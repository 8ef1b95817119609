"""Output files written whole or not at all, and a write that failed named in one line.

A file written whole (a figure, a table, a workbook, a JSON document) is written to a
temporary file beside it (``.<name>.<pid>.part``, in the same folder, so on the same file
system) and renamed over its name only once complete: a full disk, a size limit or a kill
mid-write leaves the previous file or none, never a truncated one under the real name.
A journal appended as a run goes is the exception: it keeps what it has.
"""

from __future__ import annotations

import errno
import os
import sys
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "OutputError",
    "WriteFailures",
    "cannot_write",
    "is_full",
    "replacing",
    "save_figure",
    "write_text",
]


class OutputError(Exception):
    """An output file could not be written (a full disk, a size limit, a folder made read-only):
    reported in one line naming the file (`cannot_write`), exit status 1."""


def cannot_write(file: Path | str, error: OSError, note: str = "") -> OutputError:
    """Return the `OutputError` of `error` met writing `file`: ``cannot write <file>: <reason>[; note]``."""
    return OutputError(f"cannot write {file}: {error.strerror or error}" + (f"; {note}" if note else ""))


@contextmanager
def replacing(file: Path) -> Iterator[Path]:
    """Yield a temporary path beside `file` to write; rename it over `file` when the block ends normally,
    remove it when it raises. An `OSError` in the block (or in the rename) becomes `OutputError`."""
    temporary = file.with_name(f".{file.name}.{os.getpid()}.part")
    try:
        yield temporary
        os.replace(temporary, file)
    except OSError as error:
        with suppress(OSError):
            temporary.unlink()
        raise cannot_write(file, error) from None
    except BaseException:
        with suppress(OSError):
            temporary.unlink()
        raise


def write_text(file: Path, text: str) -> None:
    """`text` as the whole of `file` (UTF-8), replacing it only once written."""
    with replacing(file) as temporary:
        temporary.write_text(text, encoding="utf-8")


def save_figure(figure: Figure, file: Path, dpi: int = 110) -> None:
    """`figure` as `file` (its format from its suffix), replacing it only once written."""
    with replacing(file) as temporary:
        figure.savefig(temporary, dpi=dpi, format=file.suffix.lstrip(".") or None)


class WriteFailures:
    """How a function run in a forked process (`rlsdrive.run.forked.Alongside`) tells its parent which file it
    could not write: it writes the one line into a pipe made before the fork and leaves quietly;
    the parent reads it back after the process failed (`raise_reported`), and says it once.

    Called in the process it was made in (where the platform cannot fork), it is the function itself.
    """

    def __init__(self, function: Callable[..., None]) -> None:
        self._function = function
        self._parent = os.getpid()
        self._read, self._write = os.pipe()

    def __call__(self, *arguments: Any) -> None:
        if os.getpid() == self._parent:
            self._function(*arguments)
            return
        # In the child: what a library prints on its way to the error (a writer's panic) is kept
        # aside, and shown only if the error is not a file that could not be written.
        with tempfile.TemporaryFile() as aside:
            stderr = os.dup(2)
            sys.stderr.flush()
            os.dup2(aside.fileno(), 2)
            try:
                self._function(*arguments)
            except OutputError as error:
                os.write(self._write, str(error).encode("utf-8", "replace")[: 4 * 1024])
                os._exit(1)  # the message is the parent's to print; no traceback
            finally:
                sys.stderr.flush()
                os.dup2(stderr, 2)
                os.close(stderr)
                aside.seek(0)
                sys.stderr.buffer.write(aside.read())

    def raise_reported(self) -> None:
        """Raise the `OutputError` the forked process reported, if it did (call after it ended)."""
        message = self.close()
        if message:
            raise OutputError(message)

    def close(self) -> str:
        """Close the pipe and return the report written into it (empty if none)."""
        if self._write < 0:
            return ""
        os.close(self._write)
        self._write = -1
        chunks = []
        os.set_blocking(self._read, False)
        with suppress(BlockingIOError):
            while chunk := os.read(self._read, 4096):
                chunks.append(chunk)
        os.close(self._read)
        return b"".join(chunks).decode("utf-8", "replace")


def is_full(error: OSError) -> bool:
    """Whether `error` is the disk's or a limit's (no space, quota, file too large, read-only)."""
    return error.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS)
