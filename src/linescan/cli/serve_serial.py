"""``linescan serve-serial``: a virtual Khepera on a pseudo-terminal, the simulator behind it.

Prints the pseudo-terminal's path (and makes ``--link`` point to it); any program that speaks
the Khepera's serial protocol (``linescan drive``, ``linescan record``, your own controller)
opens it as it would the robot's port. Ctrl-C or ``--duration`` ends the match; it then prints
the score and, with ``--truth``, writes the frames the robot saw with the simulator's truth;
``--video`` draws the match view.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_parser(sub: argparse._SubParsersAction) -> None:
    from linescan.cli.common import add_robot_argument
    from linescan.perception.registry import RECOGNISERS
    from linescan.world.rules import KICKOFFS

    parser = sub.add_parser(
        "serve-serial",
        help="a virtual Khepera on a pseudo-terminal, answering from the simulator",
        description="Open a pseudo-terminal that answers the Khepera serial protocol (B D E G "
        "H N O L T,2,N T,2,L, and linescan's Y) from a simulated match. Time is simulated by "
        "default: one control step per D command (or per T,2,N when no D came since the last "
        "frame); --real-time steps every 50 ms of wall time instead. --baud emulates the line "
        "speed. --seed, --kickoff and --opponent are linescan play's.",
    )
    parser.add_argument("--link", type=Path, default=None, help="also make this symlink to it")
    parser.add_argument("--seed", type=int, default=0, help="the simulator's seed (default 0)")
    parser.add_argument(
        "--opponent",
        action="store_true",
        help="a second robot plays with the behaviours on its own camera (as in linescan play)",
    )
    parser.add_argument(
        "--method",
        "-m",
        default=None,
        metavar="NAME",
        help=f"with --opponent: its recogniser, best or one of {', '.join(RECOGNISERS)} "
        "(default best)",
    )
    parser.add_argument("--kickoff", choices=KICKOFFS, default="rules", help="first kick-off")
    parser.add_argument("--real-time", action="store_true", help="step on the wall clock")
    parser.add_argument("--baud", type=int, default=None, help="emulate this line speed")
    parser.add_argument(
        "--duration", type=float, default=None, help="end the match at S seconds of match time"
    )
    parser.add_argument(
        "--truth",
        type=Path,
        default=None,
        metavar="FRAMES.npz",
        help="write the robot's frames with the simulator's truth when the match ends; "
        "without --duration the match ends at an hour of match time "
        "(linescan.limits.LIMITS.max_duration), so that what is kept stays bounded",
    )
    parser.add_argument(
        "--video",
        type=Path,
        default=None,
        metavar="MATCH.gif",
        help="draw the match view when the match ends (.gif, or .mp4 with imageio-ffmpeg); "
        "without --duration the match ends when the view holds as many pictures as "
        "linescan.limits.LIMITS.max_video_pictures allows",
    )
    add_robot_argument(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from linescan.cli.common import terminate_as_interrupt
    from linescan.errors import InputError
    from linescan.limits import LIMITS
    from linescan.platform.khepera.config import robot_spec
    from linescan.play.virtual_match import VirtualMatch
    from linescan.validation import as_duration, as_seed, check_output

    if args.method is not None and not args.opponent:
        raise InputError("--method is the opponent's recogniser: it needs --opponent")
    seed = as_seed(args.seed, "--seed")
    duration = None if args.duration is None else as_duration(args.duration, "--duration")
    kept = []  # what keeps every step until the match ends, so bounds its length
    if args.truth is not None:
        check_output(args.truth, "--truth", (".npz",))
        if duration is None:
            # Every step's truth is kept until the match ends: an hour of match time at most.
            duration = LIMITS.max_duration
            kept.append("--truth")
    if args.video is not None:
        from linescan.figures.match import check_video_path, longest_video

        if args.duration is None:
            # The match view holds every picture until it is written: as many as the bound.
            duration = min(LIMITS.max_duration, longest_video())
            kept.append("--video")
        check_video_path(args.video, "--video", duration=duration, inputs=[args.truth])
    from linescan.perception.registry import resolve_method
    from linescan.play.match import fitted_recogniser

    method = resolve_method(args.method or "best")
    recogniser = fitted_recogniser(method) if args.opponent else None
    with VirtualMatch(
        seed=seed,
        opponent="behaviours" if args.opponent else "none",
        recogniser=recogniser,
        kickoff=args.kickoff,
        real_time=args.real_time,
        baud_rate=args.baud,
        link=args.link,
        keep_truth=args.truth is not None or args.video is not None,
        spec=robot_spec(args.robot),
    ) as match:
        where = f"{match.port}" + (f" (linked from {args.link})" if args.link else "")
        clock = "real time" if args.real_time else "simulated time"
        if args.robot != "khepera1":
            clock += f", {args.robot} units"
        ends = "Ctrl-C ends the match"
        if kept:
            verb = "keeps" if len(kept) == 1 else "keep"
            ends += f" (or {duration:g} s of match time: {' and '.join(kept)} {verb} every step)"
        print(f"virtual Khepera on {where}, {clock}; {ends}", flush=True)
        try:
            with terminate_as_interrupt():
                match.serve(duration)
        except KeyboardInterrupt:
            print("", file=sys.stderr)
        print(match.summary(), flush=True)
        if args.truth is not None:
            match.save_truth(args.truth)
            print(f"wrote {args.truth}: the robot's frames with the simulator's truth")
        if args.video is not None:
            from linescan.figures.match import write_match_video

            pictures = write_match_video(match.trace(), args.video, world=match.platform.world)
            print(f"wrote {args.video}: {pictures} pictures of the match")
    return 0
