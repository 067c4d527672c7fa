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
import contextlib
import sys
from pathlib import Path

import numpy as np

from linescan.cli.common import add_frames_command, frame_blocks, input_files, recogniser_for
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


def format_percept(percept: Percept, start: int = 0) -> list[str]:
    """One line per frame: index (counted from ``start``), Figure 4 letters (if labelled), ball
    centre, third and distance (where the method gives one; ``cut`` where the ball touches the
    image border)."""
    from linescan.labels import labels_to_letters

    letters = labels_to_letters(percept.labels) if percept.labels is not None else None
    lines = []
    for n, third in enumerate(_third_word(percept)):
        centre = percept.ball_centre[n]
        ball = f"ball {centre:4.1f} {third}" if percept.ball_seen[n] else "no ball"
        if percept.ball_distance is not None and percept.ball_seen[n]:
            distance = percept.ball_distance[n]
            ball += " cut" if np.isnan(distance) else f" {distance:.3f} m"
        index = start + n
        row = f"{index:5d}  {letters[n]}  {ball}" if letters is not None else f"{index:5d}  {ball}"
        lines.append(row)
    return lines


class PerceptWriter:
    """Write percepts a block of frames at a time: a CSV of label codes, or an ``.npz`` with the
    labels and the percept's per-frame arrays (and the method's name); the file replaces its
    target only once every block is written."""

    def __init__(self, path: Path, method: str) -> None:
        from linescan.errors import InputError

        self.path, self.method, self.frames = path, method, 0
        self.npz = path.suffix.lower() == ".npz"
        if not self.npz and path.suffix.lower() != ".csv":
            raise InputError(f"--out must end in .csv or .npz; got {path}")
        self._stack = contextlib.ExitStack()

    def __enter__(self) -> PerceptWriter:
        from linescan.data.npz_stream import NpzWriter

        writer = NpzWriter(self.path) if self.npz else atomic_write(self.path)
        self._out = self._stack.enter_context(writer)
        return self

    def __exit__(self, *exc: object) -> bool:
        return bool(self._stack.__exit__(*exc))

    def append(self, percept: Percept) -> None:
        """Write one block's percept."""
        from linescan.errors import InputError

        self.frames += len(percept)
        if self.npz:
            arrays = {n: v for n, v in vars(percept).items() if isinstance(v, np.ndarray)}
            self._out.append(arrays)
        elif percept.labels is None:
            raise InputError(f"{self.method} gives no per-pixel labels; write an .npz instead")
        else:
            np.savetxt(self._out, percept.labels, fmt="%d", delimiter=",")

    def finish(self) -> None:
        """Complete the file (an archive's ``method`` member last)."""
        if self.npz:
            self._out.finish({"method": self.method})


def run(args: argparse.Namespace) -> int:
    from linescan.evaluation.benchmark import predict_set

    if args.out is not None:
        check_output(args.out, "--out", (".csv", ".npz"), inputs=input_files(args))
    recogniser, done = None, 0
    with contextlib.ExitStack() as stack:
        out = None
        # No progress bar where the labels are printed on the terminal.
        for block in frame_blocks(args, show=args.out is not None):
            if recogniser is None:
                recogniser = recogniser_for(args, block.camera)
                if args.out is not None:
                    out = stack.enter_context(PerceptWriter(args.out, recogniser.name))
            # A recogniser that reads the turn rate gets each frame's, where the file has them.
            percept = predict_set(recogniser, block)
            if out is None:
                # Line by line, so that a reader that goes away (``| head``) is noticed at once.
                sys.stdout.writelines(f"{line}\n" for line in format_percept(percept, done))
            else:
                out.append(percept)
            done += len(block)
        if out is not None:
            out.finish()
            stack.close()
            print(f"wrote {args.out}: {out.frames} frames labelled by {recogniser.name}")
    return 0
