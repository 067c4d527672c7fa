"""``linescan render``: one simulated K213 scanline, printed like the paper's Figure 4.

With ``--png FILE`` it also draws the paper's Figures 3 and 4 together: the field from above with
the robot, its 36° camera cone and the rays' hit points, and under it the scanline (grey level
against pixel) with each pixel coloured by what it sees.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from linescan.cli.common import add_camera_argument, world_for
from linescan.errors import InputError
from linescan.figures.scene import draw_figure, format_rendering
from linescan.validation import as_seed, check_output
from linescan.world import render

__all__ = ["DEFAULT_BALL", "DEFAULT_POSE", "add_parser", "parse_numbers", "run"]

#: The paper's Figure 3 scene: the robot on the centre spot facing the right goal (+x) ...
DEFAULT_POSE = (0.0, 0.0, 0.0)
#: ... with the ball ahead of it, a little to its left, in front of the goal mouth.
DEFAULT_BALL = (0.30, 0.05)


def _joined(values: tuple[float, ...]) -> str:
    return ",".join(f"{v:g}" for v in values)


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``linescan render``."""
    parser = subparsers.add_parser(
        "render",
        help="render one simulated scanline of the K213, or of --camera (the paper's Figures 3"
        " and 4)",
        description=(
            "Render one scanline of the simulated K213 camera and print its labels and grey"
            " levels. Coordinates are metres on the field (origin at the centre spot, x towards"
            " the right goal), angles radians counter-clockwise from +x; negative values"
            " need no '=', e.g. --pose -0.2,0.1,0.5."
        ),
    )
    parser.add_argument(
        "--seed", type=int, default=None, help="seed of the frame noise (default 0)"
    )
    parser.add_argument(
        "--camera-seed",
        type=int,
        default=None,
        help="seed of the camera's fixed pattern (default 0)",
    )
    parser.add_argument(
        "--pose",
        default=None,
        metavar="X,Y,THETA",
        help=f"robot pose (default {_joined(DEFAULT_POSE)}: centre spot, facing the right goal)",
    )
    parser.add_argument(
        "--ball",
        default=None,
        metavar="X,Y",
        help=f"ball centre, or 'none' (default {_joined(DEFAULT_BALL)})",
    )
    parser.add_argument(
        "--opponent", default=None, metavar="X,Y,THETA", help="an opponent robot (default none)"
    )
    parser.add_argument(
        "--turn-rate", default="0", metavar="W", help="turn rate in rad/s (motion blur); default 0"
    )
    parser.add_argument(
        "--noiseless", action="store_true", help="no ball texture, fixed-pattern or read noise"
    )
    parser.add_argument(
        "--png", default=None, metavar="FILE", help="also draw the scene to FILE (a .png)"
    )
    add_camera_argument(parser, "the line camera on the robot (default k213)")
    parser.set_defaults(func=run)


def parse_numbers(text: str, count: int, name: str) -> tuple[float, ...]:
    """Parse ``"a,b,..."`` into ``count`` finite floats; InputError naming ``name`` otherwise."""
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != count:
        want = ",".join("XYZ"[:count]) if count < 3 else "X,Y,THETA"
        raise InputError(f"{name} must be {count} comma-separated numbers ({want}); got {text!r}")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise InputError(f"{name} must be numbers; got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"{name} must be finite; got {text!r}")
    return values


def run(args: argparse.Namespace) -> int:
    """Render the scene the arguments describe, print it, and draw it if asked."""
    pose = DEFAULT_POSE if args.pose is None else parse_numbers(args.pose, 3, "--pose")
    if args.ball is None:
        ball: tuple[float, ...] = DEFAULT_BALL
    elif str(args.ball).strip().lower() == "none":
        ball = (math.nan, math.nan)
    else:
        ball = parse_numbers(args.ball, 2, "--ball")
    opponent = None if args.opponent is None else parse_numbers(args.opponent, 3, "--opponent")
    (turn_rate,) = parse_numbers(args.turn_rate, 1, "--turn-rate")
    seeds = {"--seed": args.seed, "--camera-seed": args.camera_seed}
    for option, seed in seeds.items():
        if seed is not None and args.noiseless:
            raise InputError(f"{option} seeds noise: it does not apply with --noiseless")
    seed, camera_seed = (0 if s is None else as_seed(s, o) for o, s in seeds.items())
    if args.png:
        check_output(args.png, "--png", (".png",))
    world = world_for(args)
    out = render(
        np.array(pose),
        np.array(ball),
        opponent_pose=None if opponent is None else np.array(opponent),
        turn_rate=turn_rate,
        rng=seed,
        camera_seed=camera_seed,
        noiseless=args.noiseless,
        world=world,
    )
    print(format_rendering(out))
    if args.png:
        draw_figure(out, args.png, world=world)
        print(f"wrote {args.png}")
    return 0
