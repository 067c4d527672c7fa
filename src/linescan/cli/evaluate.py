"""``linescan evaluate DATA --method NAME``: the benchmark's metrics on any labelled file."""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path

from linescan.cli.common import (
    add_frames_command,
    frame_blocks,
    input_files,
    read_frames,
    recogniser_for,
)
from linescan.validation import check_output


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = add_frames_command(
        sub,
        "evaluate",
        "score a recogniser on a labelled data file",
        "Score a recogniser on labelled frames (.npz from linescan generate or any other source,"
        " or a CSV of scanlines with --labels) with the benchmark's metrics, each with its 95 %"
        " Wilson interval.",
        "labelled frames, .npz or .csv",
    )
    parser.add_argument("--json", type=Path, metavar="FILE", help="write the figures as JSON")
    parser.add_argument(
        "--track",
        action="store_true",
        help="for a sequence (linescan generate episodes): score the recogniser and its tracked "
        "version side by side, over all frames and by split (stationary, turning, ...)",
    )
    parser.add_argument(
        "--sure-evidence",
        type=float,
        default=None,
        metavar="P",
        help="with --track: report a ball the recogniser is at least this sure of whatever the "
        "track says (TrackingConfig.sure_evidence; by default 0.7 for a recogniser that reads "
        "the turn rate, off for the others)",
    )
    parser.add_argument(
        "--png",
        type=Path,
        metavar="FILE",
        help="with --track: draw one episode (true ball, single-frame and tracked ball over time)",
    )
    parser.add_argument(
        "--episode", type=int, default=None, help="with --png: the episode to draw (default 0)"
    )
    parser.set_defaults(func=run)


def _run_tracked(args: argparse.Namespace, frames, recogniser) -> int:
    from linescan.evaluation.benchmark import Record
    from linescan.evaluation.report import write_records
    from linescan.evaluation.sequences import (
        SequenceBenchmarkConfig,
        SequenceBenchmarkResult,
        print_sequence_benchmark,
        score_sequence,
        sequence_splits,
    )
    from linescan.modeling.tracking import TrackingRecogniser, tracking_config_for
    from linescan.platform.simulated import robot_description
    from linescan.play.episodes import sequence_starts

    sequence_starts(frames)
    splits = sequence_splits(frames)
    config = tracking_config_for(recogniser)
    if args.sure_evidence is not None:
        config = replace(config, sure_evidence=args.sure_evidence)
    tracker = TrackingRecogniser(recogniser, robot_description(), config=config)
    single = tracker.predict_frames(frames.scanlines, frames.encoders, frames.time, frames.episode)
    tracked = tracker.track_sequence(frames.scanlines, frames.encoders, frames.time, frames.episode)
    seed = frames.meta.get("seed") if isinstance(frames.meta.get("seed"), int) else 0
    records = []
    for name, percept in ((recogniser.name, single), (tracker.name, tracked.percept)):
        for split, metrics in score_sequence(frames, percept, splits).items():
            records += [
                Record(name, m.name, f"episodes:{split}", seed, m.value, m.low, m.high, n=m.n)
                for m in metrics
            ]
    benchmark = SequenceBenchmarkConfig(
        methods=(recogniser.name,), test_seeds=(seed,), test_frames=len(frames), train_seed=-1
    )
    result = SequenceBenchmarkResult(benchmark, (recogniser.name, tracker.name), records)
    print_sequence_benchmark(result, title=f"{args.data} ({len(frames)} frames)")
    if args.json is not None:
        write_records(records, args.json)
        print(f"wrote {args.json}: {len(records)} records")
    if args.png is not None:
        from linescan.figures.tracking import plot_sequence

        episode = 0 if args.episode is None else args.episode
        plot_sequence(frames, single, tracked, episode, args.png, (recogniser.name, tracker.name))
        print(f"wrote {args.png}")
    return 0


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from linescan.errors import InputError
    from linescan.evaluation.benchmark import Record, predict_set, score_set
    from linescan.evaluation.metrics import ScoreTotals, summarise
    from linescan.evaluation.report import write_records

    if args.png is not None and not args.track:
        raise InputError("--png draws a sequence: it needs --track")
    if args.sure_evidence is not None and not args.track:
        raise InputError("--sure-evidence decides tracked frames: it needs --track")
    if args.episode is not None and args.png is None:
        raise InputError("--episode picks the episode --png draws: it needs --png")
    if args.block is not None and args.track:
        raise InputError("--track follows whole sequences: it reads the file whole, not by --block")
    if args.json is not None:
        check_output(args.json, "--json", (".json",), inputs=input_files(args))
    if args.png is not None:
        check_output(args.png, "--png", (".png",), inputs=[*input_files(args), args.json])
    if args.track:
        frames = read_frames(args)
        return _run_tracked(args, frames, recogniser_for(args, frames.camera))
    # Read, recognised and scored a block at a time; the totals give the figures of the whole.
    recogniser, totals, n_frames, seed = None, None, 0, None
    for block in frame_blocks(args):
        if recogniser is None:
            recogniser = recogniser_for(args, block.camera)
            seed = block.meta.get("seed") if isinstance(block.meta.get("seed"), int) else None
        # A model that reads the turn rate gets each frame's (on a robot, its encoders').
        part = ScoreTotals.of(score_set(block, predict_set(recogniser, block)))
        totals = part if totals is None else totals + part
        n_frames += len(block)
    metrics = summarise(totals)
    dataset = args.data.name
    table = Table(title=f"{recogniser.name} on {args.data} ({n_frames} frames)")
    for column in ("metric", "percent", "95 % interval", "k / n"):
        table.add_column(column, justify="left" if column == "metric" else "right")
    for m in metrics:
        value = "–" if math.isnan(m.value) else f"{m.value:.1f}"
        interval = "–" if math.isnan(m.low) else f"{m.low:.1f}–{m.high:.1f}"
        table.add_row(m.name, value, interval, f"{m.k} / {m.n}")
    Console(highlight=False).print(table)
    if args.json is not None:
        records = [
            Record(recogniser.name, m.name, dataset, seed, m.value, m.low, m.high, n=m.n)
            for m in metrics
        ]
        write_records(records, args.json)
        print(f"wrote {args.json}: {len(records)} records")
    return 0
