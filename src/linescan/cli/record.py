"""``linescan record --port PORT --out FILE.csv``: K213 frames off a robot, as fast as it goes.

Writes one frame a line, 64 grey levels, the CSV that ``linescan predict`` and ``evaluate`` read;
shows the frame, its labels by ``--method`` and a progress line in a terminal (nothing when
piped or with ``--quiet``). Ctrl-C ends the recording and keeps every frame read.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def add_parser(sub: argparse._SubParsersAction) -> None:
    from linescan.cli.common import add_recogniser_arguments, add_robot_argument

    parser = sub.add_parser(
        "record",
        help="record K213 scanlines from a Khepera (real or serve-serial) to a CSV",
        description="Poll the K213 (T,2,N) of the Khepera on PORT as fast as the link allows "
        "and write one frame a line to --out, the CSV format predict reads. In a terminal it "
        "shows the frame, its labels by --method and a progress line; Ctrl-C stops and keeps "
        "every frame read.",
    )
    parser.add_argument("--port", required=True, help="serial port or pyserial URL")
    parser.add_argument("--out", required=True, type=Path, metavar="FILE.csv", help="CSV to write")
    parser.add_argument("--baud", type=int, default=None, help="baud rate (default 9600)")
    parser.add_argument(
        "--timeout",
        type=float,
        default=None,
        help="seconds an answer may take beyond its time on the line (default 0.25)",
    )
    parser.add_argument("--frames", "-n", type=int, default=None, help="stop after N frames")
    parser.add_argument("--duration", type=float, default=None, help="stop after S seconds")
    parser.add_argument("--quiet", "-q", action="store_true", help="no live view")
    parser.add_argument(
        "--read",
        choices=("full", "half", "quarter", "nibble"),
        default="full",
        help="the image read: full (T,2,N: 64 pixels of 256 levels), half (T,2,S: every 2nd "
        "pixel), quarter (T,2,T: every 4th) or nibble (T,2,M: 64 pixels of 16 levels); fewer "
        "characters are faster frames, and the file records the reduced camera (default full)",
    )
    add_robot_argument(parser)
    add_recogniser_arguments(parser, data_files=False)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from linescan.cli.common import recogniser_for
    from linescan.errors import InputError
    from linescan.figures.live_view import ScanlineView
    from linescan.platform.khepera.link import KheperaLink
    from linescan.platform.khepera.recording import record_scanlines
    from linescan.validation import as_count, as_duration, check_output

    chosen = [o for o in ("method", "train", "model") if getattr(args, o) is not None]
    if chosen and args.quiet:
        raise InputError(
            f"--{chosen[0]} labels the live view, which --quiet turns off: give one or the other"
        )
    check_output(args.out, "--out", (".csv",), inputs=[args.model, args.train])
    n_frames = None if args.frames is None else as_count(args.frames, "--frames", 1)
    duration = None if args.duration is None else as_duration(args.duration, "--duration")
    from linescan.cli.common import robot_spec_for, terminate_as_interrupt
    from linescan.platform.khepera.protocol import read_camera

    spec = robot_spec_for(args)
    camera = read_camera(spec.sensors.camera, args.read)
    view = ScanlineView(f"{camera.name.upper()} on {args.port}", quiet=args.quiet)
    # A recogniser asked for is made (and its files checked) even where no view shows it.
    recogniser = recogniser_for(args, camera) if view.enabled or chosen else None

    def note(text: str) -> None:
        print(f"linescan record: {text}", file=sys.stderr)

    with KheperaLink(args.port, baud_rate=args.baud, spec=spec, on_note=note) as link:
        started = time.monotonic()

        def show(scanline, index):
            labels = None
            if recogniser is not None:
                labels = recogniser.predict(scanline[None, :]).labels
                labels = None if labels is None else labels[0]
            rate = (index + 1) / max(time.monotonic() - started, 1e-9)
            view.update(
                scanline.astype(int) * 255 // camera.max_level,
                labels,
                f"frame {index + 1}  {rate:5.1f} frames/s (link allows "
                f"{link.frame_rate(args.read):.1f})  "
                f"link failures recovered {link.stats.n_failures}",
            )

        with view, terminate_as_interrupt():
            summary = record_scanlines(
                link,
                args.out,
                n_frames=n_frames,
                duration=duration,
                on_frame=show if view.enabled else None,
                robot=args.robot,
                read=args.read,
            )
        # The rate the robot answered at (hello may have found another than --baud).
        allowed = link.frame_rate(args.read)
    how = " (stopped by Ctrl-C)" if summary.interrupted else ""
    print(
        f"wrote {args.out}: {summary.n_frames} frames in {summary.seconds:.1f} s, "
        f"{summary.frame_rate:.1f} frames/s (the link allows {allowed:.1f}); "
        f"{summary.failures} link failures recovered{how}",
        file=sys.stdout,
    )
    return 0
