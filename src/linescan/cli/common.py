"""Pieces the sub-commands share: choosing and fitting a recogniser, reading a data file."""

from __future__ import annotations

import argparse
import contextlib
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from linescan.data.frames import FrameSet
from linescan.perception.base import Recogniser
from linescan.perception.registry import DEFAULT_METHOD

if TYPE_CHECKING:
    from linescan.platform.khepera.config import KheperaSpec
    from linescan.world import WorldSpec


def add_frames_command(
    sub: argparse._SubParsersAction, name: str, summary: str, description: str, data_help: str
) -> argparse.ArgumentParser:
    """Register a command that reads a DATA file of frames and runs one recogniser on it."""
    parser = sub.add_parser(name, help=summary, description=description)
    parser.add_argument("data", type=Path, metavar="DATA", help=data_help)
    add_recogniser_arguments(parser)
    add_camera_argument(
        parser,
        "the camera DATA is of: a CSV that records none is read as NAME; a file recording "
        "another camera is refused (default: the file's own, k213 if it records none)",
    )
    from linescan.data.io import READ_BLOCK_FRAMES

    parser.add_argument(
        "--block",
        type=int,
        default=None,
        metavar="N",
        help="frames read and recognised at a time: memory holds one block, the figures are "
        f"those of the whole file (default {READ_BLOCK_FRAMES})",
    )
    return parser


def add_camera_argument(parser: argparse.ArgumentParser, what: str) -> None:
    """``--camera NAME``: a preset of :data:`linescan.cameras.CAMERAS`, checked when run (an
    unknown name is one line and exit 2)."""
    from linescan.cameras import CAMERAS

    parser.add_argument(
        "--camera", default=None, metavar="NAME", help=f"{what}; one of: {', '.join(CAMERAS)}"
    )


def add_robot_argument(parser: argparse.ArgumentParser) -> None:
    """``--robot khepera1|khepera2``: the robot's units (pulse length, speed unit) and rates."""
    from linescan.platform.khepera.config import ROBOTS

    parser.add_argument(
        "--robot",
        choices=tuple(ROBOTS),
        default="khepera1",
        help="the robot: khepera1 (1/12 mm a pulse) or khepera2 (0.08 mm a pulse); "
        "default khepera1",
    )


def robot_spec_for(args: argparse.Namespace) -> KheperaSpec:
    """The spec of ``--robot`` with ``--timeout`` applied."""
    from linescan.platform.khepera.config import robot_spec

    return robot_spec(args.robot).with_answer_timeout(args.timeout)


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Within the block SIGTERM acts as Ctrl-C (a ``KeyboardInterrupt``), so that ``kill`` ends
    ``serve-serial``, ``record`` and ``drive`` as Ctrl-C does: the link removed, the truth, the
    log or the frames so far written. The previous handler is restored afterwards."""

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, interrupt)
    except ValueError:  # not the main thread: leave SIGTERM alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def world_for(args: argparse.Namespace) -> WorldSpec:
    """The default world with the ``--camera`` of the arguments on the robot."""
    from linescan.world import DEFAULT_WORLD, world_with_camera

    camera = getattr(args, "camera", None)
    return DEFAULT_WORLD if camera is None else world_with_camera(camera)


def add_recogniser_arguments(parser: argparse.ArgumentParser, data_files: bool = True) -> None:
    """``--method``, ``--train`` and ``--model``; with ``data_files`` also ``--labels`` and
    ``--odometry`` (the companions of a DATA file, which commands reading a robot have not)."""
    from linescan.perception.registry import BEST_METHOD, METHOD_NAMES

    parser.add_argument(
        "--method",
        "-m",
        default=None,
        choices=list(METHOD_NAMES),
        metavar="NAME",
        help=f"recogniser: {', '.join(METHOD_NAMES)} (best: {BEST_METHOD}; default "
        f"{DEFAULT_METHOD}, or the --model's)",
    )
    parser.add_argument(
        "--train",
        type=Path,
        metavar="TRAIN.npz",
        help="labelled frames to fit on (default: paper-train, seed 0)",
    )
    parser.add_argument(
        "--model",
        type=Path,
        metavar="MODEL.json",
        help="a saved recogniser to use instead of fitting one",
    )
    if not data_files:
        return
    parser.add_argument(
        "--labels",
        type=Path,
        metavar="LABELS.csv",
        help="for a CSV of scanlines: a CSV of its labels, one code a pixel, a frame a line",
    )
    parser.add_argument(
        "--odometry",
        type=Path,
        metavar="ODOMETRY.csv",
        help="for a CSV of scanlines of episodes: its odometry CSV (episode, time, encoders)",
    )


def input_files(args: argparse.Namespace) -> list[Path]:
    """Every file the command reads (DATA, --labels, --odometry, --model, --train), for output
    checks."""
    names = ("data", "labels", "odometry", "model", "train")
    return [getattr(args, n) for n in names if getattr(args, n, None) is not None]


def read_frames(args: argparse.Namespace) -> FrameSet:
    """The DATA file of the command (``.npz`` or ``.csv`` with optional ``--labels``)."""
    from linescan.cameras import as_camera
    from linescan.data.io import load_frames

    camera = getattr(args, "camera", None)
    return load_frames(
        args.data,
        labels_path=getattr(args, "labels", None),
        odometry_path=getattr(args, "odometry", None),
        camera=None if camera is None else as_camera(camera),
    )


def frame_blocks(args: argparse.Namespace, show: bool = True) -> Iterator[FrameSet]:
    """The DATA file of the command a ``--block`` of frames at a time
    (:func:`linescan.data.io.iter_frames`; a CSV file is read whole, then given in blocks),
    with a progress bar of the frames read in a terminal when ``show``."""
    from linescan.cameras import as_camera
    from linescan.data.io import READ_BLOCK_FRAMES, iter_frames
    from linescan.validation import as_count

    block = READ_BLOCK_FRAMES if args.block is None else as_count(args.block, "--block", 1)
    camera = getattr(args, "camera", None)
    blocks = iter_frames(
        args.data,
        block,
        labels_path=getattr(args, "labels", None),
        odometry_path=getattr(args, "odometry", None),
        camera=None if camera is None else as_camera(camera),
    )
    return _counted(blocks, args.data, show)


def _counted(blocks: Iterator[FrameSet], path: Path, show: bool) -> Iterator[FrameSet]:
    """``blocks``, counted on a progress bar out of the frames an archive's header states."""
    from linescan.data.npz_stream import check_member_sizes
    from linescan.errors import DataFileError
    from linescan.progress import Progress

    total = None
    if show and path.suffix.lower() == ".npz":
        try:  # a file that cannot be read is refused by the reader, with its own words
            rows = [m.shape[0] for m in check_member_sizes(path) if m.name == "scanlines"]
            total = rows[0] if rows and rows[0] else None
        except DataFileError:
            total = None
    with Progress(quiet=total is None) as progress:
        task = progress.add_task(f"reading {path.name}", total=total or 0)
        for block in blocks:
            yield block
            progress.advance(task, len(block))


def recogniser_for(args: argparse.Namespace, camera: object = None) -> Recogniser:
    """The recogniser the arguments ask for, fitted.

    ``--model`` loads a saved one (its method must match ``--method`` where that is given);
    otherwise ``--method`` is fitted on ``--train`` or on paper-train seed 0 rendered with
    ``camera`` (the DATA file's; default the K213).
    """
    from linescan.data.io import load_frames
    from linescan.data.protocols import paper_train
    from linescan.errors import InputError
    from linescan.perception.registry import load_recogniser, make_recogniser, resolve_method

    if args.model is not None:
        if args.train is not None:
            raise InputError("give --model or --train, not both")
        recogniser = load_recogniser(args.model)
        if args.method is not None and recogniser.name != resolve_method(args.method):
            raise InputError(
                f"--model {args.model} holds method {recogniser.name!r}, not {args.method!r}"
            )
        return recogniser
    method = resolve_method(args.method or DEFAULT_METHOD)
    recogniser = make_recogniser(method)
    if not recogniser.learns and args.train is None:
        return recogniser
    if args.train is not None:
        train = load_frames(args.train)
    elif camera is None:
        train = paper_train(0)
    else:
        from linescan.world import world_with_camera

        train = paper_train(0, world=world_with_camera(camera))
    if recogniser.learns and train.labels is None:
        raise InputError(f"{args.train} has no labels to fit {method} on")
    return recogniser.fit(train.scanlines, train.labels, camera=train.camera)
