"""The command line run as a process of its own, for the tests of how a signal ends it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def linescan_process(*argv: str) -> Iterator[subprocess.Popen]:
    """``python -m linescan ARGV`` on this test run's ``sys.path``, its stdout a text pipe;
    killed if the block leaves it running."""
    process = subprocess.Popen(
        [sys.executable, "-m", "linescan", *argv],
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    try:
        yield process
    finally:
        if process.poll() is None:
            process.kill()


def ended_by_sigterm(process: subprocess.Popen) -> str:
    """Send SIGTERM, check that the process ends as Ctrl-C ends it (exit status 0) and return
    what it printed."""
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=30) == 0
    return process.stdout.read()
