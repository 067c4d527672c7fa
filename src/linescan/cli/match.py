"""``linescan match``: the behaviours measured over many seeded episodes, condition by condition."""

from __future__ import annotations

import argparse


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``linescan match``."""
    from linescan.cli.common import add_camera_argument

    parser = subparsers.add_parser(
        "match",
        help="measure the behaviours over seeded episodes (percept, truth, fuzzy-v2, 1v1, ...)",
        description=(
            "Play N seeded episodes from random kick-offs for each condition: percept (the"
            " --method recogniser's percept), truth (the true labels), fuzzy-v2, 1v1 (percept"
            " against the same behaviours), track and no-model (percept with the ball track,"
            " and with no ball model)."
            " Prints goals, scoring share, own goals, time to the first goal, collisions, time"
            " stuck, time to the ball and search time, each with a 95 % interval."
        ),
    )
    parser.add_argument("--episodes", "-n", type=int, default=50, help="episodes (default 50)")
    parser.add_argument(
        "--duration", type=float, default=120.0, help="simulated seconds each (default 120)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the episodes (default 0)")
    parser.add_argument(
        "--method",
        "-m",
        default="best",
        metavar="NAME",
        help="recogniser of percept, 1v1, track and no-model (default best)",
    )
    parser.add_argument(
        "--conditions",
        default="percept,truth,fuzzy-v2,1v1",
        metavar="LIST",
        help="which conditions, comma-separated, of percept, truth, fuzzy-v2, 1v1, track,"
        " no-model, policy (default percept,truth,fuzzy-v2,1v1; track is percept with the ball"
        " track, no-model is percept with no ball model: each frame judged alone, policy is the"
        " shipped learned policy on the best percept)",
    )
    parser.add_argument(
        "--workers", type=int, default=2, help="processes playing side by side (default 2)"
    )
    parser.add_argument("--json", default=None, metavar="FILE", help="write the records as JSON")
    parser.add_argument("--png", default=None, metavar="FILE", help="plot the study to FILE.png")
    add_camera_argument(parser, "the robots' line camera (default k213)")
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the study the arguments describe, print it, and write what was asked."""
    from linescan.evaluation.match import run_match_study
    from linescan.evaluation.match_report import print_match_study
    from linescan.evaluation.report import write_json
    from linescan.figures.match_study import plot_match_study
    from linescan.limits import LIMITS
    from linescan.play.match import MatchConfig
    from linescan.validation import as_count, as_duration, check_output

    # The sizes and the outputs first, each naming its option: nothing is played for a run
    # that cannot finish or cannot write its result.
    episodes = as_count(args.episodes, "--episodes", 1, LIMITS.max_episodes)
    duration = as_duration(args.duration, "--duration")
    workers = as_count(args.workers, "--workers", 1, LIMITS.max_processes)
    if args.json:
        check_output(args.json, "--json", (".json",))
    if args.png:
        check_output(args.png, "--png", (".png",), inputs=[args.json])
    conditions = tuple(c.strip() for c in str(args.conditions).split(",") if c.strip())
    config = MatchConfig(
        episodes=episodes,
        duration=duration,
        seed=args.seed,
        method=args.method,
        conditions=conditions,
        workers=workers,
        camera=args.camera or "k213",
    )
    study = run_match_study(config, quiet=args.quiet)
    print_match_study(study)
    if args.json:
        write_json(study, args.json)
        print(f"wrote {args.json}")
    if args.png:
        plot_match_study(study, args.png)
        print(f"wrote {args.png}")
    return 0
