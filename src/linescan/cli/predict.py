"""``linescan predict DATA --method NAME [--model FILE.json] [--out FILE]``: label frames.

Reads a ``.npz`` frame set (array ``scanlines``, N × 64 uint8 on the K213) or a CSV of raw
scanlines (one frame per line, 64 integers 0–255 on the K213; a file of another camera records
it, or is named with ``--camera``) with :func:`linescan.data.load_frames`, runs one recogniser
and prints each frame's labels as Figure 4's letters ('o' wall, '*' ball, '+' goal, 'r' robot)
with the ball's centre and image third; or writes them to ``--out`` (a CSV of label codes, one
frame per line, or an ``.npz`` with the labels and the percept's per-frame arrays).

The recogniser is fitted on ``--train`` or on ``paper-train`` (seed 0, rendered with the data's
camera), or loaded from a saved ``--model``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from linescan.cli.common import add_frames_command, input_files, read_frames, recogniser_for
from linescan.files import atomic_write
from linescan.representations.percept import Percept
from linescan.validation import check_output


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = add_frames_command(
        sub,
        "predict",
        "recognise the objects in a file of frames",
        "Label each frame of DATA (.npz or .csv) with one method and print the labels as the"
        " paper's Figure 4 letters ('o' wall, '*' ball, '+' goal, 'r' robot) with the ball's"
        " centre, or write them with --out.",
        "frames, .npz or .csv",
    )
    parser.add_argument(
        "--out", type=Path, default=None, help="write labels to FILE (.csv or .npz)"
    )
    parser.set_defaults(func=run)


def _third_word(percept: Percept) -> list[str]:
    from linescan.labels import Third

    return [Third(t).name.lower() if t >= 0 else "-" for t in percept.ball_third]


def format_percept(percept: Percept) -> list[str]:
    """One line per frame: index, Figure 4 letters (if labelled), ball centre, third and distance
    (where the method gives one; ``cut`` where the ball touches the image border)."""
    from linescan.labels import labels_to_letters

    letters = labels_to_letters(percept.labels) if percept.labels is not None else None
    lines = []
    for n, third in enumerate(_third_word(percept)):
        centre = percept.ball_centre[n]
        ball = f"ball {centre:4.1f} {third}" if percept.ball_seen[n] else "no ball"
        if percept.ball_distance is not None and percept.ball_seen[n]:
            distance = percept.ball_distance[n]
            ball += " cut" if np.isnan(distance) else f" {distance:.3f} m"
        row = f"{n:5d}  {letters[n]}  {ball}" if letters is not None else f"{n:5d}  {ball}"
        lines.append(row)
    return lines


def write_percept(percept: Percept, path: Path, method: str) -> None:
    """Write a percept: CSV of label codes, or ``.npz`` with labels and per-frame arrays."""
    from linescan.errors import InputError

    suffix = path.suffix.lower()
    if suffix == ".csv":
        if percept.labels is None:
            raise InputError(f"{method} gives no per-pixel labels; write an .npz instead")
        with atomic_write(path) as handle:
            np.savetxt(handle, percept.labels, fmt="%d", delimiter=",")
    elif suffix == ".npz":
        arrays = {
            name: value for name, value in vars(percept).items() if isinstance(value, np.ndarray)
        }
        arrays["method"] = np.array(method)
        with atomic_write(path) as handle:
            np.savez_compressed(handle, **arrays)
    else:
        raise InputError(f"--out must end in .csv or .npz; got {path}")


def run(args: argparse.Namespace) -> int:
    if args.out is not None:
        check_output(args.out, "--out", (".csv", ".npz"), inputs=input_files(args))
    frames = read_frames(args)
    recogniser = recogniser_for(args, frames.camera)
    # A recogniser that reads the turn rate gets each frame's, where the file has them.
    from linescan.evaluation.benchmark import predict_set

    percept = predict_set(recogniser, frames)
    if args.out is None:
        # Line by line, so that a reader that goes away (``| head``) is noticed at once.
        sys.stdout.writelines(f"{line}\n" for line in format_percept(percept))
    else:
        write_percept(percept, args.out, recogniser.name)
        print(f"wrote {args.out}: {len(percept)} frames labelled by {recogniser.name}")
    return 0
