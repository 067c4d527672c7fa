"""``linescan benchmark``: the paper's Table 2 reproduced, beside the paper's numbers; with
``--robustness``, every method's figures when the world changes."""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from linescan.errors import InputError
from linescan.limits import LIMITS
from linescan.validation import as_count, check_output


def parse_seeds(text: str) -> tuple[int, ...]:
    """``"0-9"``, ``"3"`` or ``"0,2,5"`` (ranges inclusive) as a tuple of seeds."""
    shown = text if len(text) <= 40 else text[:37] + "..."
    ranges: list[range] = []
    try:
        for part in text.split(","):
            part = part.strip()
            low, _, high = part[1:].partition("-") if "-" in part[1:] else ("", "", "")
            if high:
                ranges.append(range(_seed(part[0] + low), _seed(high) + 1))
            else:
                ranges.append(range(_seed(part), _seed(part) + 1))
    except ValueError:
        raise InputError(f"--seeds takes e.g. 0-9 or 0,3,5; got {shown!r}") from None
    # Counted before any list is made: "0-99999999999" must not allocate its range.
    as_count(sum(len(r) for r in ranges), "--seeds' count of seeds", 1, LIMITS.max_seeds)
    return tuple(dict.fromkeys(seed for r in ranges for seed in r))


def _seed(text: str) -> int:
    """One seed of ``--seeds``: digits only, within the seed limit (ValueError otherwise)."""
    text = text.strip()
    if not text.isdigit() or not text.isascii() or len(text) > LIMITS.max_integer_digits:
        raise ValueError(text)
    seed = int(text)
    if seed > LIMITS.max_seed:
        raise ValueError(text)
    return seed


def _seeds_text(seeds: tuple[int, ...]) -> str:
    """The ``--seeds`` text of a tuple of seeds: ``0-9`` for a run, else ``0,3,5``."""
    if len(seeds) > 1 and seeds == tuple(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}-{seeds[-1]}"
    return ",".join(str(s) for s in seeds)


def parse_methods(text: str) -> tuple[str, ...]:
    """A comma-separated list of method names (``all`` or ``paper`` as shorthands)."""
    from linescan.perception.registry import (
        ALIASES,
        METHOD_NAMES,
        PAPER_METHODS,
        RECOGNISERS,
    )

    if text == "all":
        return tuple(RECOGNISERS)
    if text == "paper":
        return PAPER_METHODS
    given = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in given if n not in METHOD_NAMES]
    if unknown or not given:
        raise InputError(f"unknown method(s) {unknown or text!r}; known: {', '.join(METHOD_NAMES)}")
    return tuple(dict.fromkeys(ALIASES.get(n, n) for n in given))


def parse_cameras(text: str) -> tuple[str, ...]:
    """A comma-separated list of camera names, or ``none``; unknown names are refused."""
    from linescan.cameras import camera_by_name

    if text.strip().lower() == "none":
        return ()
    given = [n.strip() for n in text.split(",") if n.strip()]
    return tuple(dict.fromkeys(camera_by_name(n).name for n in given))


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "benchmark",
        help="reproduce the paper's Table 2 beside its numbers",
        description="Generate paper-train and paper-test for each seed and one large-test, fit "
        "every recogniser on paper-train, score it, and print the paper's Table 2 with our "
        "figures beside the paper's, then every other metric and where each method fails. "
        "With --robustness: fit every recogniser on paper-train of the standard world and "
        "score it on large-test-like sets rendered in changed worlds (noise, light, exposure, "
        "ball and wall tones, another camera, an opponent), against the standard world.",
    )
    from linescan.evaluation.benchmark import BenchmarkConfig

    defaults = BenchmarkConfig()
    seeds = _seeds_text(defaults.seeds)
    parser.add_argument(
        "--seeds", default=None, help=f"paper-train/paper-test seeds (default {seeds})"
    )
    parser.add_argument(
        "--large",
        type=int,
        default=None,
        metavar="N",
        help=f"large-test frames (default {defaults.large_n}; 0 leaves it out); with "
        "--robustness, the frames of each world's set (default 2000)",
    )
    parser.add_argument(
        "--large-seed",
        type=int,
        default=None,
        help=f"seed of large-test (default {defaults.large_seed}); with --robustness, of every "
        "world's set (default 3000)",
    )
    parser.add_argument(
        "--methods", default="all", help="comma-separated method names, 'paper' or 'all' (default)"
    )
    parser.add_argument(
        "--cameras",
        default=None,
        metavar="NAMES",
        help="other line cameras to score the paper's methods and the recommended ones on, "
        f"comma-separated, or 'none' (default {','.join(defaults.cameras)})",
    )
    parser.add_argument("--json", type=Path, metavar="FILE", help="write every figure as JSON")
    parser.add_argument("--png", type=Path, metavar="FILE", help="draw bars and a Figure-5 plot")
    parser.add_argument(
        "--robustness",
        action="store_true",
        help="score every method in changed worlds instead of the paper's protocol (--seeds "
        "does not apply)",
    )
    parser.add_argument(
        "--episodes",
        action="store_true",
        help="score single-frame recognisers and their tracked versions side by side on "
        "episodes (sequences) instead: fitted on episodes seed 100, scored on --large-seed "
        "(default 1000) with --large frames (default 4000); --methods default "
        "pixelnet-motion,pixelnet-sim,neuro-fuzzy,fuzzy-v2",
    )
    _add_play_options(parser)
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def _add_play_options(parser: argparse.ArgumentParser) -> None:
    """The options that play in the simulator: search matches, search and situation trials."""
    parser.add_argument(
        "--search",
        type=int,
        default=0,
        metavar="EPISODES",
        help="with --episodes: also play EPISODES paired matches of 60 s with no ball model "
        "(each frame alone), the ball memory and the ball track (best recogniser), and print "
        "search spells, time out of view and searching, time to the ball and goals side by side",
    )
    parser.add_argument(
        "--search-trials",
        type=int,
        default=0,
        metavar="TRIALS",
        help="with --episodes: also play TRIALS paired lost-ball trials (the robot turns away "
        "from the ball or the ball rolls away, then the player searches) with no ball model, "
        "the ball memory and the ball track, on the best recogniser's percept and on the true "
        "labels, and print search times, the share found within the cap and paired changes",
    )
    parser.add_argument(
        "--situations",
        type=int,
        default=0,
        metavar="N",
        help="instead: play N seeded situation trials per kind (the ball against a side wall, "
        "in a corner, in the goal mouth off-centre, in the open) with the behaviours on best, "
        "truth and fuzzy-v2, and print per kind the share that scores within 20 s",
    )


def run(args: argparse.Namespace) -> int:
    if args.json is not None:
        check_output(args.json, "--json", (".json",))
    if args.png is not None:
        check_output(args.png, "--png", (".png",), inputs=[args.json])
    if args.large is not None:
        as_count(args.large, "--large")
    if args.robustness and args.episodes:
        raise InputError("give --robustness or --episodes, not both")
    _check_mode_options(args)
    if args.situations:
        return _run_situations(args)
    if args.robustness:
        return _run_robustness(args)
    if args.episodes:
        return _run_episodes(args)
    from linescan.evaluation.benchmark import BenchmarkConfig, run_benchmark
    from linescan.evaluation.report import print_benchmark, write_json
    from linescan.figures.benchmark import plot_benchmark

    # Unset options keep the config's defaults (one place for them).
    given = {
        "seeds": None if args.seeds is None else parse_seeds(args.seeds),
        "cameras": None if args.cameras is None else parse_cameras(args.cameras),
        "large_n": args.large,
        "large_seed": args.large_seed,
    }
    config = BenchmarkConfig(
        methods=parse_methods(args.methods), **{k: v for k, v in given.items() if v is not None}
    )
    result = run_benchmark(config, quiet=args.quiet)
    print_benchmark(result)
    _write(result, args, write_json, plot_benchmark)
    return 0


def _check_mode_options(args: argparse.Namespace) -> None:
    """The counts of matches and trials within ``LIMITS.max_episodes``; an option the chosen
    mode would not use is refused, not silently dropped."""
    mode = "--robustness" if args.robustness else "--episodes" if args.episodes else None
    as_count(args.situations, "--situations", 0, LIMITS.max_episodes)
    if args.situations:
        if mode is not None:
            raise InputError(f"--situations does not apply with {mode}")
        for option, given in (
            ("--seeds", args.seeds),
            ("--cameras", args.cameras),
            ("--large", args.large),
            ("--large-seed", args.large_seed),
            ("--png", args.png),
        ):
            if given is not None:
                raise InputError(f"{option} does not apply to --situations")
        if args.methods != "all":
            raise InputError("--methods does not apply to --situations (best, truth, fuzzy-v2)")
    for option, given in (("--search", args.search), ("--search-trials", args.search_trials)):
        if given and not args.episodes:
            raise InputError(f"{option} applies only with --episodes")
        as_count(given, option, 0, LIMITS.max_episodes)
    if mode is not None:
        for option, given in (("--seeds", args.seeds), ("--cameras", args.cameras)):
            if given is not None:
                raise InputError(f"{option} does not apply to {mode}")


def _run_situations(args: argparse.Namespace) -> int:
    from linescan.evaluation.report import write_json
    from linescan.evaluation.situations import print_situations, run_situations

    study = run_situations(args.situations, quiet=args.quiet)
    print_situations(study)
    _write(study, args, write_json, None)
    return 0


def _run_robustness(args: argparse.Namespace) -> int:
    from linescan.evaluation.report import print_robustness, write_json
    from linescan.evaluation.robustness import RobustnessConfig, run_robustness
    from linescan.figures.robustness import plot_robustness

    if args.large == 0:
        raise InputError("--large must be >= 1 with --robustness (frames of each world's set)")
    given = {"n_frames": args.large, "seed": args.large_seed}
    config = RobustnessConfig(
        methods=parse_methods(args.methods), **{k: v for k, v in given.items() if v is not None}
    )
    result = run_robustness(config, quiet=args.quiet)
    print_robustness(result)
    _write(result, args, write_json, plot_robustness)
    return 0


def _run_episodes(args: argparse.Namespace) -> int:
    from linescan.evaluation.report import write_json
    from linescan.evaluation.sequences import (
        SequenceBenchmarkConfig,
        print_sequence_benchmark,
        run_sequence_benchmark,
    )

    if args.png is not None:
        raise InputError(
            "--png does not apply to --episodes (linescan evaluate --track --png draws a sequence)"
        )
    kwargs: dict[str, object] = {}
    if args.large_seed is not None:
        kwargs["test_seeds"] = (args.large_seed,)
    if args.large is not None:
        if args.large == 0:
            raise InputError("--large must be >= 1 with --episodes (frames of the test set)")
        kwargs["test_frames"] = args.large
    if args.methods != "all":
        # Names or aliases ("best"); the config resolves and checks them.
        kwargs["methods"] = tuple(m.strip() for m in args.methods.split(",") if m.strip())
    result = run_sequence_benchmark(SequenceBenchmarkConfig(**kwargs), quiet=args.quiet)
    print_sequence_benchmark(result)
    if args.search:
        from linescan.evaluation.search import compare_search, print_search

        comparison = compare_search(n_matches=args.search)
        print_search(comparison)
        result = replace(result, records=[*result.records, *comparison.records])
    if args.search_trials:
        from linescan.evaluation.search import print_trials, run_search_trials

        trials = run_search_trials(n_trials=args.search_trials)
        print_trials(trials)
        result = replace(result, records=[*result.records, *trials.records])
    _write(result, args, write_json, None)
    return 0


def _write(result: object, args: argparse.Namespace, write_json, plot) -> None:
    if args.json is not None:
        write_json(result, args.json)
        print(f"wrote {args.json}: {len(result.records)} records")
    if args.png is not None:
        plot(result, args.png)
        print(f"wrote {args.png}")
