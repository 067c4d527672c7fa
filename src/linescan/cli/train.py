"""``linescan train --out FILE.json``: train the pixel network on simulated frames (regime 2).

With the defaults it re-creates the model the package ships, byte for byte on the same machine:
the training frames and the fit are drawn from ``--seed``.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def add_parser(sub: argparse._SubParsersAction) -> None:
    from linescan.training import TRAINING, TRAINING_SETS

    parser = sub.add_parser(
        "train",
        help="train the pixel network on simulated frames (the shipped model)",
        description="Render the training frames (still scenes of the large-test mix, with turns "
        "up to the robot's fastest and near balls, and chunks of episodes, in worlds that vary, "
        "an opponent in a share of them, from seeds apart from every test set) and fit the "
        "pixel network on them; the defaults re-create the shipped model (pixelnet-sim).",
    )
    parser.add_argument("--out", type=Path, required=True, metavar="FILE.json", help="model file")
    parser.add_argument("--seed", type=int, default=0, help="seed of the frames and fit (0)")
    parser.add_argument(
        "--frames",
        type=int,
        default=None,
        metavar="N",
        help=f"training frames (default the set's: {TRAINING.n_frames} for the shipped one)",
    )
    parser.add_argument(
        "--epochs", type=int, default=None, metavar="N", help="passes over the frames"
    )
    parser.add_argument(
        "--channels", type=int, default=None, metavar="C", help="channels of the hidden layers"
    )
    parser.add_argument(
        "--mirror-average",
        action="store_true",
        help="the model scores each frame also mirrored and adds the two (twice the cost)",
    )
    parser.add_argument(
        "--turn-input",
        action="store_true",
        help="the model also takes the robot's turn rate (from the encoders; docs/tracking.md)",
    )
    parser.add_argument(
        "--set",
        dest="training_set",
        choices=sorted(TRAINING_SETS),
        default="shipped",
        help="training set: the shipped model's, 'motion' (fast turns, near balls, episodes, "
        "more and nearer opponents), 'playing' (the same with half of the chunks episodes, "
        "150000 frames: pixelnet-motion with --turn-input), 'default-world' (every chunk in "
        "the default world) or 'prior' (a quarter of the chunks in it); docs/pixelnet.md",
    )
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from linescan.limits import LIMITS
    from linescan.training import TRAINING_SETS, train_pixelnet
    from linescan.validation import as_count, as_seed, check_output

    # Every size is checked before a frame is rendered, each naming its option and bound.
    check_output(args.out, "--out", (".json",))
    as_seed(args.seed, "--seed")
    if args.frames is not None:
        as_count(args.frames, "--frames", minimum=1)
    params: dict[str, object] = {}
    if args.epochs is not None:
        params["n_epochs"] = as_count(args.epochs, "--epochs", 1, LIMITS.max_epochs)
    if args.channels is not None:
        params["channels"] = as_count(args.channels, "--channels", 1, LIMITS.max_units)
    if args.mirror_average:
        params["mirror_average"] = True
    if args.turn_input:
        params["turn_input"] = True
    model = train_pixelnet(
        seed=args.seed,
        n_frames=args.frames,
        spec=TRAINING_SETS[args.training_set],
        params=params,
        quiet=args.quiet,
    )
    model.save(args.out)
    print(f"wrote {args.out}: {model.name}, training loss {model.training_loss_:.4f}")
    return 0
