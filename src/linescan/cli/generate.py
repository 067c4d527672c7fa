"""``linescan generate PROTOCOL --seed S --out FILE.npz``: write a labelled data set."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def add_parser(sub: argparse._SubParsersAction) -> None:
    from linescan.cli.common import add_camera_argument
    from linescan.play.datasets import DATA_SETS

    parser = sub.add_parser(
        "generate",
        help="generate a labelled data set (paper-train, paper-test, large-test, opponent-test)",
        description="Render a data set of the paper's protocol in the simulated world and write "
        "it as .npz (scanlines, labels and per-frame truth) or as CSV (scanlines, and labels "
        "beside them in FILE.labels.csv; for episodes also FILE.odometry.csv: episode, time and "
        "the wheel encoders of each frame).",
    )
    parser.add_argument(
        "protocol",
        choices=list(DATA_SETS),
        metavar="PROTOCOL",
        help=f"one of: {', '.join(DATA_SETS)}",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of every draw (default 0)")
    parser.add_argument("--out", required=True, type=Path, help="output file, .npz or .csv")
    parser.add_argument(
        "--frames",
        "-n",
        type=int,
        default=None,
        help="number of frames (every protocol but paper-train; episodes: default 2000)",
    )
    parser.add_argument(
        "--camera-seed",
        type=int,
        default=0,
        help="seed of the camera's fixed-pattern noise (default 0)",
    )
    parser.add_argument(
        "--opponents",
        type=float,
        default=None,
        metavar="FRACTION",
        help="fraction of frames with an opponent robot ahead of the camera (test protocols; "
        "default 0, and 0.5 for opponent-test)",
    )
    add_camera_argument(parser, "the line camera the set is rendered with (default k213)")
    parser.add_argument("--quiet", "-q", action="store_true", help="print nothing")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from linescan.cli.common import world_for
    from linescan.data.writing import FrameSetWriter
    from linescan.errors import InputError
    from linescan.labels import Label
    from linescan.play.datasets import generate_blocks, joined_meta
    from linescan.progress import Progress
    from linescan.validation import as_count, check_output

    check_output(args.out, "--out", (".npz", ".csv"))
    suffix = args.out.suffix.lower()
    labels_path = odometry_path = None
    if suffix == ".csv":
        labels_path = args.out.with_suffix(".labels.csv")
        check_output(labels_path, "--out's labels file", (".csv",))
        if args.protocol == "episodes":
            odometry_path = args.out.with_suffix(".odometry.csv")
            check_output(odometry_path, "--out's odometry file", (".csv",))
    kwargs: dict[str, object] = {"camera_seed": args.camera_seed}
    if args.frames is not None:
        if args.protocol == "paper-train":
            raise InputError("--frames does not apply to paper-train (always 110 frames)")
        # Episodes are played in one piece; the other sets are written a block at a time.
        limit = "max_batch_frames" if args.protocol == "episodes" else "max_frames"
        kwargs["n"] = as_count(args.frames, "-n (--frames)", minimum=1, limit=limit)
    kwargs["world"] = world_for(args)
    seen = {"ball": 0, "turning": 0, "robot": 0}
    metas = []
    with (
        Progress(quiet=args.quiet) as progress,
        FrameSetWriter(args.out, labels_path, odometry_path) as out,
    ):
        task = progress.add_task(f"generating {args.protocol}", total=args.frames or 1)
        for block in generate_blocks(args.protocol, args.seed, opponents=args.opponents, **kwargs):
            out.append(block)
            metas.append(block.meta)
            seen["ball"] += int((block.labels == Label.BALL).any(axis=1).sum())
            seen["turning"] += int(np.count_nonzero(block.turn_rate))
            seen["robot"] += int((block.labels == Label.ROBOT).any(axis=1).sum())
            progress.advance(task, len(block) if args.frames else 1)
        out.finish(joined_meta(metas))
    if not args.quiet:
        print(
            f"wrote {args.out}: {out.frames} frames of {args.protocol} (seed {args.seed}, camera"
            f" {out.camera.describe()}), "
            f"{seen['ball']} with the ball in view, {seen['turning']} while turning,"
            f" {seen['robot']} with an opponent in view"
        )
    return 0
