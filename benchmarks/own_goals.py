"""Where the 1 v 1 own goals come from: what the robot did before its own goal.

Plays ``linescan match``'s ``1v1`` condition (the behaviours on ``best`` against their twin,
``play.match.play_matches``) for ``-n`` episodes of ``--duration`` s on ``--seed`` and, for
every own goal (the rules' own goal: the last robot to start touching the ball before it went
in plays for the team that defends that goal), prints from the 2 s before it: the behaviour
that robot ran at its last step before the goal, the share of those 2 s it pushed (dribble,
wall or mouth push), how far the ball lay from the robot's own goal line 2 s and 1 s before,
which team touched the ball last 1 s before, and the robot's believed heading error. A summary line
counts the own goals by their last behaviour and how many began with the ball already within
a ball diameter of the own goal line. A script that prints, not a test.
"""

from __future__ import annotations

import argparse
import collections

import numpy as np

from linescan.behaviour import DEFAULT_BEHAVIOUR
from linescan.behaviour.player import BEHAVIOURS
from linescan.modeling.odometry import wrap_angle
from linescan.play.match import conditions_for, play_matches
from linescan.world.rules import to_attack_frame

WINDOW = 40  # control steps kept: 2 s at 20 Hz
PUSHES = ("dribble", "wall", "mouth")


def _step_record(platform, player) -> dict[str, np.ndarray]:
    truth = platform.truth
    team = np.arange(truth.robot_pose.shape[0]) % 2
    true_pose = to_attack_frame(truth.robot_pose, team)
    heading_error = np.abs(wrap_angle(player.pose.pose[:, 2] - true_pose[:, 2]))
    return {
        "active": player.active.copy(),
        "heading_error": heading_error,
        "ball": truth.ball_xy.copy(),
        "last_touch": truth.last_touch.copy(),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=50, help="episodes (default 50)")
    parser.add_argument("--duration", type=float, default=120.0, help="seconds (default 120)")
    parser.add_argument("--seed", type=int, default=3, help="platform seed (default 3)")
    args = parser.parse_args()
    half_length = None
    window: collections.deque = collections.deque(maxlen=WINDOW)
    before: dict[str, np.ndarray] = {}
    events: list[tuple] = []

    def on_step(platform, player, percept) -> None:
        nonlocal half_length
        half_length = 0.5 * platform.pitch.length
        window.append(_step_record(platform, player))
        own = platform.truth.own_goals.copy()
        if "own" in before:
            for match, team in zip(*np.nonzero(own > before["own"]), strict=True):
                events.append((platform.truth.time, match, team, list(window)))
        before["own"] = own

    play_matches(conditions_for("best")["1v1"], args.n, args.duration, args.seed, on_step=on_step)
    print(
        f"1v1 on best, {args.n} episodes of {args.duration:g} s, seed {args.seed}: "
        f"{len(events)} own goals"
    )
    by_behaviour: collections.Counter = collections.Counter()
    at_line = 0
    for time, match, team, steps in events:
        robot = 2 * match + team
        # The own goal line in the robot's attack frame is x = -half_length; the field's ball
        # is turned into it for team 1.
        sign = 1.0 if team == 0 else -1.0
        gap = [sign * s["ball"][match, 0] + half_length for s in (steps[0], steps[len(steps) // 2])]
        # The last record is of the kick-off after the goal: the step before it is the last
        # the robot played.
        last = BEHAVIOURS[steps[-2]["active"][robot]]
        pushed = np.mean([BEHAVIOURS[s["active"][robot]] in PUSHES for s in steps[:-1]])
        toucher = steps[len(steps) // 2]["last_touch"][match]
        by_behaviour[last] += 1
        at_line += gap[0] < DEFAULT_BEHAVIOUR.ball_diameter
        print(
            f"  t={time:6.2f} s match {match:2d} team {team}: last {last:9s} pushed {pushed:4.0%};"
            f" ball {gap[0]:+.3f} / {gap[1]:+.3f} m from its goal line 2 s / 1 s before;"
            f" last touch 1 s before: {'own team' if toucher == team else 'opponent'};"
            f" heading error {steps[-2]['heading_error'][robot]:.2f} rad"
        )
    print(
        f"by last behaviour: {dict(by_behaviour)}; ball within a diameter of the own goal "
        f"line 2 s before: {at_line} of {len(events)}"
    )


if __name__ == "__main__":
    main()
