"""The ``linescan`` command line.

Each sub-command lives in a module of this package exposing ``add_parser(subparsers)``, which
registers the command and sets ``func`` to the function that runs it. A user error
(:class:`~linescan.errors.LinescanError`) is printed on one line to stderr and exits with 2.

Nothing ends in a traceback that the user did not cause: a Ctrl-C while the commands load (numba
takes half a second), while one runs or as it ends exits with 130; a reader of stdout that goes
away ends the command quietly with 141; a stdout or stderr closed before the start
(``linescan render >&-``) is /dev/null, and the command runs as usual. This module imports
nothing heavy, so that it is listening for Ctrl-C as early as it can.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import signal
import sys
import threading
from collections.abc import Sequence

from linescan.errors import LinescanError

__all__ = ["main"]

#: Sub-command modules, in the order ``linescan --help`` lists them.
COMMANDS = (
    "benchmark",
    "evaluate",
    "predict",
    "train",
    "learn",
    "generate",
    "render",
    "play",
    "match",
    "tournament",
    "record",
    "drive",
    "serve-serial",
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every available sub-command."""
    from linescan import __version__

    parser = argparse.ArgumentParser(
        prog="linescan",
        description="Recognise walls, ball and goal in one-dimensional camera images.",
    )
    parser.add_argument("--version", action="version", version=f"linescan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        # A command's module is its name with '-' as '_' (serve-serial: serve_serial.py).
        module_name = f"linescan.cli.{name.replace('-', '_')}"
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name == module_name:
                continue
            raise
        module.add_parser(sub)
    return parser


#: A value such as ``-0.2,0.1,0`` that argparse would otherwise take for an option.
_NEGATIVE_VALUE = re.compile(r"-[\d.]+(e-?\d+)?(,-?[\d.]+(e-?\d+)?)*")


def _glue_negative_values(argv: Sequence[str]) -> list[str]:
    """Turn ``--pose -0.2,0,0`` into ``--pose=-0.2,0,0`` so that argparse accepts it."""
    out: list[str] = []
    for arg in argv:
        if (
            out
            and out[-1].startswith("--")
            and "=" not in out[-1]
            and _NEGATIVE_VALUE.fullmatch(arg)
        ):
            out[-1] = f"{out[-1]}={arg}"
        else:
            out.append(arg)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments; None reads ``sys.argv`` and means the program itself is running (the
        ``linescan`` script, ``python -m linescan``): a Ctrl-C after the command has finished
        then ends the process as SIGINT does, without a traceback, instead of raising in the
        caller.
    """
    _closed_streams_to_devnull()
    try:
        return _run(argv)
    except BrokenPipeError:  # while the help or a usage message was written
        return _stdout_closed()
    except KeyboardInterrupt:
        # Ctrl-C while the commands load, or between the command's end and the return.
        return _INTERRUPTED
    finally:
        if argv is None and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_DFL)


def _closed_streams_to_devnull() -> None:
    """A stdout or stderr closed before the start (``>&-``, which Python shows as
    ``sys.stdout is None``) becomes /dev/null, on its own file descriptor too: what would be
    printed is dropped, a file the command opens cannot take the descriptor's place, and the exit
    status is the command's."""
    for fd, name in ((1, "stdout"), (2, "stderr")):
        if getattr(sys, name) is not None:
            continue
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.fstat(fd)
        except OSError:  # the descriptor is closed: /dev/null takes its place
            os.dup2(devnull, fd)
            os.close(devnull)
            devnull = fd
        setattr(sys, name, open(devnull, "w", closefd=devnull != fd))


def _run(argv: Sequence[str] | None) -> int:
    """Parse the arguments and run the command, its errors one line each."""
    from linescan.allocator import keep_heap
    from linescan.files import Terminated

    keep_heap()  # the commands play and train many steps: keep the freed heap (allocator.py)

    parser = build_parser()
    args = parser.parse_args(_glue_negative_values(sys.argv[1:] if argv is None else argv))
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        status = args.func(args)
        # Flush here, where a closed stdout can still be caught, not at the interpreter's exit.
        sys.stdout.flush()
    except LinescanError as exc:
        print(f"linescan {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return _stdout_closed()
    except OSError as exc:
        print(f"linescan {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return _INTERRUPTED
    except Terminated as exc:
        return int(exc.code)
    return 0 if status is None else int(status)


#: Exit statuses of a run cut short: Ctrl-C (SIGINT) and a reader that went away (SIGPIPE).
_INTERRUPTED = 128 + signal.SIGINT
_PIPE_CLOSED = 128 + signal.SIGPIPE


def _stdout_closed() -> int:
    """The reader of stdout went away (``linescan predict ... | head``): stop without a word.

    stdout is pointed at /dev/null so that the interpreter's own flush at exit does not raise
    again (the recipe of Python's signal documentation).
    """
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return _PIPE_CLOSED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
