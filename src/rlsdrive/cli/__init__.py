"""The ``rlsdrive`` command line: `parser` says what can be typed, `commands` wires what it does."""

from __future__ import annotations

import sys
from collections.abc import Sequence

from rlsdrive.cli.commands import UsageError
from rlsdrive.cli.parser import build_parser

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``rlsdrive`` command; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        status: int = args.handler(args)
        return status
    except UsageError as error:
        print(f"rlsdrive: error: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader (head, less) went away: not an error of ours.
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("rlsdrive: interrupted", file=sys.stderr)
        return 130
