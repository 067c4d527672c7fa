"""``linescan play``: one simulated match of the behaviours, optionally drawn as a GIF."""

from __future__ import annotations

import argparse


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``linescan play``."""
    from linescan.cli.common import add_camera_argument
    from linescan.perception.registry import RECOGNISERS

    parser = subparsers.add_parser(
        "play",
        help="play one simulated match (one robot against an empty goal, or 1 v 1)",
        description=(
            "Play one match in the simulator from a seeded kick-off (or, with --situation, one"
            " situation trial): the behaviours (mouth > back-out > wall > avoid > dribble >"
            " defend > approach > search) on the recogniser's percept of each rendered frame."
            " Prints goals, own goals, the time to the first goal and the collisions."
        ),
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the match (default 0)")
    parser.add_argument(
        "--duration", type=float, default=60.0, help="simulated seconds (default 60)"
    )
    parser.add_argument(
        "--method",
        "-m",
        default="best",
        metavar="NAME",
        help=f"recogniser: best, truth (the true labels) or one of {', '.join(RECOGNISERS)}"
        " (default best)",
    )
    parser.add_argument(
        "--opponent", action="store_true", help="a second robot plays with the same behaviours"
    )
    parser.add_argument(
        "--kickoff",
        choices=("rules", "random"),
        default="rules",
        help="first kick-off: the rules' (default) or a random scene",
    )
    parser.add_argument(
        "--out", default=None, metavar="FILE", help="draw the match to FILE (.gif, or .mp4)"
    )
    parser.add_argument(
        "--situation",
        default=None,
        metavar="KIND",
        help="instead of a kick-off, one seeded situation trial: wall, corner, mouth or open "
        "(the ball against a side wall, in a corner, in the goal mouth off-centre, in the "
        "open); it ends at the first goal or --duration",
    )
    add_camera_argument(parser, "the robots' line camera (default k213)")
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Play the match the arguments describe and print its figures."""
    from linescan.cli.common import world_for
    from linescan.evaluation.match_report import format_episode
    from linescan.figures.match import check_video_path, write_match_video
    from linescan.perception.registry import resolve_method
    from linescan.play.match import TRUTH, Condition
    from linescan.play.recording import record_match
    from linescan.validation import as_duration, as_seed

    as_seed(args.seed, "--seed")
    duration = as_duration(args.duration, "--duration")
    world = world_for(args)
    method = TRUTH if args.method == TRUTH else resolve_method(args.method)
    out = None
    if args.out is not None:
        out = check_video_path(args.out, "--out", duration=duration, world=world)
    condition = Condition("play", method, method, opponent=args.opponent)
    if args.situation is not None:
        return _play_situation(args, condition, duration, world, out)
    # Without --out nothing is drawn, so no step is kept: memory does not grow with --duration.
    result, trace = record_match(
        condition,
        duration,
        args.seed,
        kickoff=args.kickoff,
        quiet=args.quiet,
        world=world,
        keep_trace=out is not None,
    )
    camera = "" if args.camera is None else f", camera {args.camera}"
    print(
        f"{method}, {args.duration:g} s, seed {args.seed}"
        + (", 1 v 1" if args.opponent else "")
        + camera
    )
    print(format_episode(result))
    if out is not None:
        pictures = write_match_video(trace, out)
        print(f"wrote {out} ({pictures} pictures)")
    return 0


def _play_situation(args: argparse.Namespace, condition, duration: float, world, out) -> int:
    """``--situation KIND``: one seeded scene of that kind, played until a goal or the end."""
    from linescan.errors import InputError
    from linescan.figures.match import write_match_video
    from linescan.play.situations import (
        SITUATION_KINDS,
        SituationConfig,
        check_situation_kind,
        play_situations,
        situation_scenes,
    )

    kind = check_situation_kind(args.situation, "--situation")
    if args.opponent:
        raise InputError("--situation plays one robot: --opponent does not apply")
    if args.camera is not None:
        raise InputError("--situation plays the K213: --camera does not apply")
    scenes = situation_scenes(1, args.seed, kinds=(kind,), world=world)
    config = SituationConfig(cap=duration)
    result, trace = play_situations(
        condition, scenes, args.seed, config=config, trace=out is not None
    )
    print(
        f"{condition.method}, situation {kind} (of {', '.join(SITUATION_KINDS)}), seed {args.seed}"
    )
    if result.scored[0]:
        print(f"scored after {result.time[0]:.2f} s")
    elif result.own_goal[0]:
        print(f"own goal after {result.time[0]:.2f} s")
    else:
        print(f"no goal in {duration:g} s")
    if out is not None:
        pictures = write_match_video(trace, out)
        print(f"wrote {out} ({pictures} pictures)")
    return 0
