"""The ``rlsdrive`` command line: `parser` says what can be typed, `commands` wires what it does.

Exit status: 0 done; 1 the robot, the bench or a run failed, or work was lost
with the processes or the cluster doing it (one line on stderr); 2 bad input
(one line naming it, before any work); 130 interrupted (Ctrl-C); 143
terminated (SIGTERM). Interrupted or terminated, runs in progress end their
journals with the reason and worker processes are stopped. Our own warnings
(a worker process lost and its tasks done again, a kernel cache rebuilt) are
one line each on stderr.
"""

from __future__ import annotations

import signal
import sys
import threading
import warnings
from collections.abc import Sequence
from types import FrameType
from typing import TextIO

from rlsdrive.cli.edge import UsageError
from rlsdrive.cli.parser import build_parser
from rlsdrive.run.batch import LostWorkError

__all__ = ["Terminated", "main"]


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is, so that it unwinds as for Ctrl-C."""


def _terminate(number: int, frame: FrameType | None) -> None:
    raise Terminated(signal.Signals(number).name)


def _warning_line(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """Our own warnings (a worker lost and its tasks done again, a kernel cache rebuilt) in one line;
    any other as Python shows it."""
    text = (
        f"rlsdrive: warning: {message}\n"
        if category.__module__.startswith("rlsdrive.")
        else warnings.formatwarning(message, category, filename, lineno, line)
    )
    (sys.stderr if file is None else file).write(text)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``rlsdrive`` command; returns the exit status."""
    with warnings.catch_warnings():
        warnings.showwarning = _warning_line
        return _main(argv)


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        args = parser.parse_args(argv)
        status: int = args.handler(args)
        return status
    except LostWorkError as error:
        print(f"rlsdrive: {error}", file=sys.stderr)
        return 1
    except UsageError as error:
        print(f"rlsdrive: error: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader (head, less) went away: not an error of ours.
        sys.stderr.close()
        return 0
    except Terminated:
        print("rlsdrive: terminated (SIGTERM)", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print("rlsdrive: interrupted", file=sys.stderr)
        return 130
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
