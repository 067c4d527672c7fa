"""``linescan tournament``: controllers against each other, 1 v 1, every pairing."""

from __future__ import annotations

import argparse

#: linescan.play.controllers.DEFAULT_PLAYERS, spelt out: importing the controllers would slow
#: every --help (a test checks the two agree).
DEFAULT_PLAYERS = "behaviours-best,behaviours-truth,chaser,policy"


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``linescan tournament``."""
    parser = subparsers.add_parser(
        "tournament",
        help="controllers against each other, 1 v 1 (behaviours-best, behaviours-truth, chaser)",
        description=(
            "Play every pairing of the --players 1 v 1, each controller on its own camera, over"
            " N seeded episodes from random kick-offs (each kick-off played twice, the sides"
            " swapped). Prints per pairing the wins, draws and losses, the goals, the goal"
            " difference per episode with its 95 % interval and each side's own goals."
        ),
    )
    parser.add_argument(
        "--players",
        default=DEFAULT_PLAYERS,
        metavar="LIST",
        help=f"controllers, comma-separated (default {DEFAULT_PLAYERS}); a name it does not know"
        " is refused with the list of those it knows",
    )
    parser.add_argument(
        "--episodes", "-n", type=int, default=50, help="episodes per pairing, even (default 50)"
    )
    parser.add_argument(
        "--duration", type=float, default=120.0, help="simulated seconds each (default 120)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the episodes (default 0)")
    parser.add_argument(
        "--workers", type=int, default=2, help="processes playing side by side (default 2)"
    )
    parser.add_argument("--json", default=None, metavar="FILE", help="write the records as JSON")
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Play the tournament the arguments describe, print it, and write what was asked."""
    from linescan.evaluation.report import write_json
    from linescan.evaluation.tournament import print_tournament, run_tournament
    from linescan.limits import LIMITS
    from linescan.play.controllers import check_players
    from linescan.play.tournament import TournamentConfig, check_episodes
    from linescan.validation import as_count, as_duration, as_seed, check_output

    # The sizes, the names and the output first, each naming its option: nothing is played for
    # a run that cannot finish or cannot write its result.
    episodes = check_episodes(args.episodes, "--episodes")
    duration = as_duration(args.duration, "--duration")
    players = check_players([p.strip() for p in str(args.players).split(",")], "--players")
    seed = as_seed(args.seed, "--seed")
    workers = as_count(args.workers, "--workers", 1, LIMITS.max_processes)
    if args.json:
        check_output(args.json, "--json", (".json",))
    config = TournamentConfig(
        players=players, episodes=episodes, duration=duration, seed=seed, workers=workers
    )
    study = run_tournament(config, quiet=args.quiet)
    print_tournament(study)
    if args.json:
        write_json(study, args.json)
        print(f"wrote {args.json}")
    return 0
