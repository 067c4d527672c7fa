"""What the learned recogniser makes of a ball held against the body, and what the flank
sensors' check (``modeling.ball.filling_the_view``) buys.

Part 1 plays the situation trials' scenes (``situation_scenes``, seed ``--seed``, N of each kind)
for 20 s on the true labels and, at every step where the robot pushes with its front sensors
touching (the dribbles, ``Player`` ``touching``), tabulates the true labels' ball extent
against ``best``'s on the same frame: filling the view, cut by the left border only, by the
right only, whole (not cut), or not seen; and the mean reading (share of full scale) of the
flank sensor on the ball's side (a proximity sensor off the heading within ``front_sector``)
by how far the ball truly lies off the heading.

Part 2 plays the same scenes on ``best`` three times, side by side on the same platform seed:
with the default player; with the same player told nothing of the flank sensors
(``Player(flank_check=False)``, as before the check); and, for the ceiling, with ``best``'s ball
extent replaced by the true labels' wherever the robot pushes touching and both see the ball.
It prints the trials that scored per kind.
A script that prints, not a test.
"""

from __future__ import annotations

import argparse
import itertools
from dataclasses import replace

import numpy as np

from linescan.behaviour import DEFAULT_BEHAVIOUR, Player
from linescan.behaviour.situation import flank_readings, front_contact
from linescan.control.loop import ControlLoop, LoopHooks
from linescan.modeling.odometry import wrap_angle
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.match import TRUTH, fitted_recogniser, perceiver_for
from linescan.play.situations import SITUATION_KINDS, situation_scenes

CLASSES = ("fills", "cut left", "cut right", "whole", "unseen")
OFF_HEADING = (0.0, 10.0, 20.0, 30.0)  # degrees: the bins of the flank readings


def _extent_class(extent: np.ndarray, n_pixels: int) -> np.ndarray:
    left, right = extent[:, 0] == 0, extent[:, 1] == n_pixels - 1
    seen = extent[:, 0] >= 0
    return np.select([~seen, left & right, left, right], [4, 0, 1, 2], 3)


def _flank_reading(observation, platform, rows) -> np.ndarray:
    """Rows' true angle of the ball off the heading (degrees) and the reading of the flank
    sensor on its side, shape (R, 2)."""
    truth, description = platform.truth, platform.description
    offset = truth.ball_xy - truth.robot_pose[:, :2]  # one robot a match
    off = np.degrees(wrap_angle(np.arctan2(offset[:, 1], offset[:, 0]) - truth.robot_pose[:, 2]))
    left, right = flank_readings(observation, description, DEFAULT_BEHAVIOUR).T
    return np.column_stack([np.abs(off), np.where(off > 0, left, right)])[rows]


def _true_extents_while_pushing(percept, true, rows):
    """``percept`` with the true labels' ball extent on ``rows`` where both see the ball."""
    rows = rows & percept.ball_seen & true.ball_seen
    extent = np.where(rows[:, np.newaxis], true.ball_extent, percept.ball_extent)
    seen = extent[:, 0] >= 0
    centre = np.where(seen, extent.sum(axis=1) / 2.0, np.nan)
    return replace(percept, ball_seen=seen, ball_centre=centre, ball_extent=extent)


def _play(kinds, n, seed, method, blind_flank=False, tabulate=None, oracle=False) -> np.ndarray:
    """Trials of each kind that scored in 20 s; with ``tabulate`` (a recogniser), the extents
    while pushing counted into a 5 × 5 table (rows true labels, columns the recogniser)."""
    scenes = situation_scenes(n, seed, kinds=kinds)
    count = scenes.kind.shape[0]
    platform = SimulatedPlatform(count, 1, seed=seed)
    recogniser = None if method == TRUTH else fitted_recogniser(method)
    player = Player(platform.description, platform.pitch, flank_check=not blind_flank)
    own = perceiver_for(recogniser, platform)
    other = None if tabulate is None else perceiver_for(tabulate, platform)
    truth = perceiver_for(None, platform)
    side = np.zeros(count, dtype=np.int8)
    table = np.zeros((5, 5), dtype=np.int64)
    readings: list[np.ndarray] = []
    n_pixels = platform.description.n_pixels

    def perceive(observation):
        percept = own(observation)
        if player.pushing.shape != side.shape:
            return percept
        contact = front_contact(observation, platform.description, DEFAULT_BEHAVIOUR)
        rows = (side == 0) & contact & player.pushing
        if other is not None:
            true = _extent_class(truth(observation).ball_extent, n_pixels)[rows]
            got = _extent_class(other(observation).ball_extent, n_pixels)[rows]
            np.add.at(table, (true, got), 1)
            readings.append(_flank_reading(observation, platform, rows))
        if oracle:
            percept = _true_extents_while_pushing(percept, truth(observation), rows)
        return percept

    def stepped(loop, now) -> None:
        goal = platform.truth.scored
        first = (side == 0) & (goal != 0)
        side[first] = goal[first]

    steps = round(20.0 / platform.description.control_period)
    hooks = LoopHooks(before=lambda loop: loop.steps >= steps or (side != 0).all(), stepped=stepped)
    first = platform.place(scenes.robot_pose, scenes.ball_xy)
    ControlLoop(platform, player, perceive, hooks, first).run()
    scored = [int((side[scenes.kind == SITUATION_KINDS.index(k)] > 0).sum()) for k in kinds]
    if tabulate is not None:
        return table, np.concatenate(readings)
    return np.array(scored)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=100, help="scenes of each kind (default 100)")
    parser.add_argument("--seed", type=int, default=0, help="scenes and platform (default 0)")
    args = parser.parse_args()
    kinds = ("wall", "corner", "open")
    table, flank = _play(kinds, args.n, args.seed, TRUTH, tabulate=fitted_recogniser("best"))
    print(
        f"pushing steps of {args.n} wall, corner and open scenes on the true labels, seed "
        f"{args.seed}: the ball's extent, true labels (rows) against best (columns)"
    )
    print(" " * 12 + "".join(f"{c:>11s}" for c in CLASSES) + "   best agrees")
    for name, row in zip(CLASSES, table, strict=True):
        share = row[CLASSES.index(name)] / max(1, row.sum())
        print(f"{name:>12s}" + "".join(f"{v:11d}" for v in row) + f"   {share:6.1%}")
    print("\nthe same steps: the flank sensor on the ball's side, mean reading (steps)")
    for low, high in itertools.pairwise(OFF_HEADING):
        rows = (flank[:, 0] >= low) & (flank[:, 0] < high)
        mean = flank[rows, 1].mean() if rows.any() else float("nan")
        print(f"  ball {low:2.0f}–{high:2.0f}° off the heading: {mean:.2f} ({int(rows.sum())})")
    print(f"\nbest, scored in 20 s of {args.n} each ({', '.join(kinds)}), same scenes and seed:")
    runs = (
        ("flank check (default)", {}),
        ("no flank check", {"blind_flank": True}),
        ("true extents pushing", {"oracle": True}),
    )
    for label, options in runs:
        got = _play(kinds, args.n, args.seed, "best", **options)
        print(f"  {label:22s} " + "  ".join(f"{k} {v:3d}" for k, v in zip(kinds, got, strict=True)))


if __name__ == "__main__":
    main()
