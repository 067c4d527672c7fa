"""``linescan drive --port PORT``: the behaviours on the Khepera at the other end of a serial line.

Runs :class:`~linescan.behaviour.player.Player` with the chosen recogniser on a real Khepera or
on ``linescan serve-serial``, and with ``--log RUN.npz`` keeps every frame, percept, behaviour,
believed pose and command (and the frames as ``RUN.csv`` for ``predict`` and ``evaluate``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _triple(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected X,Y,THETA; got {text!r}")
    try:
        x, y, theta = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected three numbers X,Y,THETA; got {text!r}"
        ) from None
    return x, y, theta


def add_parser(sub: argparse._SubParsersAction) -> None:
    from linescan.cli.common import add_recogniser_arguments, add_robot_argument

    parser = sub.add_parser(
        "drive",
        help="play with the behaviours on a Khepera over its serial line (real or serve-serial)",
        description="Run the behaviours with the chosen recogniser on the Khepera at PORT, step "
        "by step (D, N, H, T,2,N), for --duration seconds of the robot's clock or --steps "
        "steps; --log writes every step. The start pose is in the robot's attack frame: origin "
        "on the centre spot, +x towards the goal it attacks; negative values need no '='.",
    )
    parser.add_argument("--port", required=True, help="serial port or pyserial URL")
    parser.add_argument("--baud", type=int, default=None, help="baud rate (default 9600)")
    parser.add_argument(
        "--timeout",
        type=float,
        default=None,
        help="seconds an answer may take beyond its time on the line (default 0.25)",
    )
    parser.add_argument("--duration", type=float, default=120.0, help="seconds (default 120)")
    parser.add_argument("--steps", type=int, default=None, help="stop after N control steps")
    parser.add_argument(
        "--start-pose",
        type=_triple,
        default=None,
        metavar="X,Y,THETA",
        help="where the robot stands (default: own half, facing the attacked goal)",
    )
    parser.add_argument(
        "--no-pace",
        action="store_true",
        help="do not hold each step to the 50 ms control period, and count --duration in "
        "control steps (for a serve-serial in simulated time)",
    )
    parser.add_argument(
        "--virtual",
        action="store_true",
        help="the robot is linescan serve-serial: take its kick-off placements (the Y "
        "extension); not with --start-pose, never with a real Khepera",
    )
    parser.add_argument("--log", type=Path, default=None, metavar="RUN.npz", help="write the log")
    parser.add_argument(
        "--video",
        type=Path,
        default=None,
        metavar="DRIVE.gif",
        help="draw the drive: the believed pose over the field, the frames and their labels",
    )
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    add_robot_argument(parser)
    add_recogniser_arguments(parser, data_files=False)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from linescan.behaviour.player import Player
    from linescan.cli.common import recogniser_for
    from linescan.control.drive import drive
    from linescan.errors import InputError
    from linescan.limits import LIMITS
    from linescan.platform.khepera.client import KheperaPlatform
    from linescan.progress import Progress
    from linescan.validation import as_count, as_duration, check_output

    if args.start_pose is not None and args.virtual:
        raise InputError(
            "--start-pose places a real robot; with --virtual serve-serial places it at each"
            " kick-off: give one or the other"
        )
    duration = as_duration(args.duration, "--duration")
    steps = (
        None if args.steps is None else as_count(args.steps, "--steps", 1, LIMITS.max_control_steps)
    )
    inputs = [args.model, args.train]
    if args.log is not None:
        check_output(args.log, "--log", (".npz",), inputs)
        check_output(args.log.with_suffix(".csv"), "--log's CSV", (".csv",), inputs)
    from linescan.cli.common import robot_spec_for, terminate_as_interrupt

    spec = robot_spec_for(args)
    if args.video is not None:
        from linescan.figures.match import check_video_path

        seconds = duration if steps is None else steps * spec.units.control_period
        check_video_path(args.video, "--video", duration=seconds, inputs=[*inputs, args.log])
    recogniser = recogniser_for(args)
    with KheperaPlatform(
        args.port,
        baud_rate=args.baud,
        start_pose=args.start_pose,
        pace=not args.no_pace,
        virtual_placement=args.virtual,
        spec=spec,
        on_note=lambda text: print(f"linescan drive: {text}", file=sys.stderr),
    ) as platform:
        player = Player(platform.description, platform.pitch)
        period = platform.description.control_period
        if steps is None and args.no_pace:
            # Unpaced steps are simulated time (serve-serial): the duration is a count of steps.
            steps = round(duration / period)
        total = steps if steps is not None else round(duration / period)
        with Progress(quiet=args.quiet) as progress, terminate_as_interrupt():
            task = progress.add_task(f"driving {args.port}", total=total)
            log = drive(
                platform,
                player,
                recogniser,
                steps=steps,
                duration=None if steps is not None else duration,
                on_step=lambda step, log: progress.advance(task),
                meta={
                    "port": args.port,
                    "robot": args.robot,
                    "baud_rate": platform.timing.baud_rate,
                    "method": recogniser.name,
                    "robot_version": list(platform.version),
                    "link_step_rate": platform.timing.step_rate,
                },
            )
        stats = platform.link.stats
        log.meta["link_failures"] = dict(stats.failures)
    print(log.summary())
    if args.log is not None and len(log):
        csv_path = log.save(args.log)
        print(f"wrote {args.log} and {csv_path}")
    if args.video is not None and len(log):
        from linescan.figures.drive import write_drive_video

        pictures = write_drive_video(log.arrays(), log.meta, args.video)
        print(f"wrote {args.video}: {pictures} pictures")
    return 2 if "link_error" in log.meta else 0
