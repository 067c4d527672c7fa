"""Speed of the Khepera serial link on a pseudo-terminal: round trips, the codec, and recording.

The virtual Khepera runs in a child process (so client and robot do not share one interpreter)
behind the tests' scripted platform, whose every frame is a formula of its step: a recording can
then be checked for dropped or repeated frames. Three measurements, each beside its target:

- a protocol round trip (command out, answer in and checked) without line-speed emulation,
  per command, against the 2 ms target;
- the pure codec (format the command, parse and check the answer), for comparison;
- ``record`` at 115200 baud with the virtual robot emulating the line speed: frames per second
  against what the line allows, and every frame checked to be the next one.

Run e.g. ``taskset -c 0 python benchmarks/serial_link.py``. (Not ``serial.py``: a script of that
name would shadow pyserial's ``serial`` package.) A script that prints, not a test.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from linescan.data.io import load_scanlines_csv
from linescan.platform.khepera.config import DEFAULT_KHEPERA
from linescan.platform.khepera.link import KheperaLink, link_timing
from linescan.platform.khepera.protocol import (
    format_answer,
    format_command,
    parse_answer,
)
from linescan.platform.khepera.recording import record_scanlines
from linescan.platform.khepera.virtual import VirtualKhepera
from scripted_platform import ScriptedPlatform

#: The round-trip target of the issue, seconds.
ROUND_TRIP_TARGET = 0.002


def _serve(baud_rate, ports, stop):
    with VirtualKhepera(ScriptedPlatform(), baud_rate=baud_rate) as virtual:
        ports.put(virtual.port)
        virtual.serve_in_thread()
        stop.wait()


class ServerProcess:
    """The virtual Khepera in a child process; its port once it is up."""

    def __init__(self, baud_rate: int | None) -> None:
        context = multiprocessing.get_context("fork")
        ports, self._stop = context.Queue(), context.Event()
        self._process = context.Process(target=_serve, args=(baud_rate, ports, self._stop))
        self._process.start()
        self.port = ports.get(timeout=10)

    def __enter__(self) -> ServerProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._process.join(timeout=5)


def round_trips(n: int) -> dict[str, list[float]]:
    times: dict[str, list[float]] = {}
    with ServerProcess(None) as server, KheperaLink(server.port) as link:
        for key, args in (("H", ()), ("N", ()), ("D", (10, -10)), ("T,2,N", ())):
            link.query(key, args)
            samples = []
            for _ in range(n):
                start = time.perf_counter()
                link.query(key, args)
                samples.append(time.perf_counter() - start)
            times[key] = samples
        assert link.stats.n_failures == 0
    return times


def codec_time(n: int) -> float:
    answer = format_answer("T,2,N", np.arange(64) * 3)[:-2]
    start = time.perf_counter()
    for _ in range(n):
        format_command("T,2,N")
        parse_answer("T,2,N", answer)
    return (time.perf_counter() - start) / n


def recording(baud_rate: int | None, n_frames: int) -> tuple[float, float, int, int]:
    """Frames/s; the rate the line allows for the bytes actually sent; frames written; and
    frames that were not the robot's next one."""
    with ServerProcess(baud_rate) as server, tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "frames.csv")
        with KheperaLink(server.port, baud_rate=baud_rate) as link:
            summary = record_scanlines(link, out, n_frames=n_frames)
        frames = load_scanlines_csv(out)
    scripted = ScriptedPlatform()
    # Each T,2,N steps the virtual robot once: frame j must be step j + 1.
    expected = np.stack([scripted.scanline(k) for k in range(1, len(frames) + 1)])
    wrong = int(np.count_nonzero(np.any(frames != expected, axis=1)))
    characters = sum(len(format_command("T,2,N")) + len(format_answer("T,2,N", f)) for f in frames)
    line_rate = len(frames) / DEFAULT_KHEPERA.serial.transfer_time(characters, baud_rate or 115200)
    return summary.frame_rate, line_rate, summary.n_frames, wrong


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--round-trips", type=int, default=2000)
    parser.add_argument("--frames", type=int, default=400)
    args = parser.parse_args()

    print(f"protocol round trip on a pty, no line-speed emulation ({args.round_trips} each):")
    print(f"  {'command':8s} {'median':>9s} {'p99':>9s} {'target':>8s} {'median/target':>14s}")
    for key, samples in round_trips(args.round_trips).items():
        median = statistics.median(samples)
        p99 = float(np.quantile(samples, 0.99))
        print(
            f"  {key:8s} {median * 1e3:7.3f} ms {p99 * 1e3:7.3f} ms"
            f" {ROUND_TRIP_TARGET * 1e3:6.1f} ms {median / ROUND_TRIP_TARGET:14.3f}"
        )
    codec = codec_time(20000)
    print(f"  codec alone (format T,2,N + parse its answer): {codec * 1e6:.1f} us")

    rate, line_rate, written, wrong = recording(None, args.frames * 5)
    print(
        f"record without line-speed emulation: {rate:.0f} frames/s ({1e3 / rate:.2f} ms a frame),"
        f" {rate / line_rate:.1f}x what 115200 baud carries for these frames; {written} frames,"
        f" {wrong} not the robot's next one"
    )
    for baud in (115200, 38400):
        allowed = link_timing(baud).camera_rate
        frames = args.frames if baud == 115200 else args.frames // 4
        rate, line_rate, written, wrong = recording(baud, frames)
        print(
            f"record at {baud} baud (line speed emulated): {rate:.2f} frames/s; the line allows "
            f"{line_rate:.2f} for these frames (ratio {rate / line_rate:.3f}) and {allowed:.2f} "
            f"for the longest ones; {written} frames, {wrong} not the robot's next one"
        )


if __name__ == "__main__":
    main()
