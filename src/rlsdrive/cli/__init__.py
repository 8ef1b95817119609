"""The ``rlsdrive`` command line: `parser` says what can be typed, `commands` wires what it does.

Exit status: 0 done; 1 the robot, the bench or a run failed, or an output
(a file, standard output) could not be written (one line on stderr); 2 bad
input (one line naming it, before any work); 130 interrupted (Ctrl-C); 143
terminated (SIGTERM). Interrupted or terminated, runs in
progress end their journals with the reason and worker processes are stopped.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Sequence
from types import FrameType

from rlsdrive.cli.edge import UsageError
from rlsdrive.cli.parser import build_parser
from rlsdrive.report.files import OutputError

__all__ = ["Terminated", "main"]


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is, so that it unwinds as for Ctrl-C."""


def _terminate(number: int, frame: FrameType | None) -> None:
    raise Terminated(signal.Signals(number).name)


def _drop_stdout() -> bool:
    """Whether standard output cannot be written (what is still buffered cannot be flushed); if so,
    it is pointed at the null device, so that the interpreter's own flush at exit finds nothing to
    fail on (the recipe of the `signal` module's documentation, for a closed pipe)."""
    try:
        sys.stdout.flush()
    except OSError:
        pass
    else:
        return False
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, sys.stdout.fileno())
        os.close(null)
    except (OSError, ValueError, AttributeError):  # not a real file (captured): nothing left to flush
        pass
    return True


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``rlsdrive`` command; returns the exit status."""
    parser = build_parser()
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        args = parser.parse_args(argv)
        status: int = args.handler(args)
        sys.stdout.flush()  # here, not at exit: a full standard output is said in one line
        return status
    except UsageError as error:
        print(f"rlsdrive: error: {error}", file=sys.stderr)
        return 2
    except OutputError as error:
        print(f"rlsdrive: {error}", file=sys.stderr)
        return 1
    except BrokenPipeError:
        # The reader (head, less) went away: not an error of ours.
        _drop_stdout()
        sys.stderr.close()
        return 0
    except OSError as error:
        if not _drop_stdout():
            raise
        print(f"rlsdrive: cannot write to standard output: {error.strerror or error}", file=sys.stderr)
        return 1
    except Terminated:
        print("rlsdrive: terminated (SIGTERM)", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print("rlsdrive: interrupted", file=sys.stderr)
        return 130
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
