"""Where odometry drifts in the wall play, and how much the walls' odometry takes off it.

Plays the situation trials' wall and corner scenes (``situation_scenes``, seed ``--seed``, N of
each) on the true labels for ``--seconds`` with two players side by side on the same platform
seed:

* ``walls``: the default player (each goal seen whole sets the heading, the pose kept on the
  pitch, half the travel believed while the body presses an obstacle: ``docs/behaviour.md``);
* ``plain``: odometry alone with the goal fixes at 15 % a frame and all the travel believed,
  as before those changes (``play.episodes.EPISODE_BEHAVIOUR``, ``keep_on_pitch=False``,
  ``flank_check=False``: the ``episodes`` protocol's player).

For each it prints the trials that scored, the mean position and heading error (believed
against true) over the trials' steps, the median of each trial's largest, and, per control
step, the heading error the wheels
add (encoder turn against true turn) while the simulator has the body push a wall or robot
(``MatchTruth.pushed``) and while it does not. A script that prints, not a test.
"""

from __future__ import annotations

import argparse

import numpy as np

from linescan.behaviour import DEFAULT_BEHAVIOUR, Player
from linescan.control.loop import ControlLoop, LoopHooks
from linescan.modeling.odometry import counter_difference
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.episodes import EPISODE_BEHAVIOUR
from linescan.play.situations import situation_scenes
from linescan.play.truth import truth_perceiver


def _play(player_args: dict, n: int, seed: int, seconds: float) -> dict[str, float]:
    scenes = situation_scenes(n, seed, kinds=("wall", "corner"))
    count = scenes.kind.shape[0]
    platform = SimulatedPlatform(count, 1, seed=seed)
    player = Player(platform.description, platform.pitch, **player_args)
    first = platform.place(scenes.robot_pose, scenes.ball_xy)
    live = np.ones(count, dtype=bool)
    scored = np.zeros(count, dtype=bool)
    worst = np.zeros((count, 2))
    turns: list[np.ndarray] = []
    errors: list[np.ndarray] = []
    last: dict[str, np.ndarray] = {}
    wheel_base = platform.description.wheel_base

    def stepped(loop: ControlLoop, now) -> None:
        truth = platform.truth
        encoders = np.asarray(loop.observation.encoders, dtype=np.int64)
        if last:
            pulses = counter_difference(encoders, last["encoders"])
            counted = pulses * platform.description.pulse_length
            wheel_turn = (counted[:, 1] - counted[:, 0]) / wheel_base
            true_turn = np.angle(np.exp(1j * (truth.robot_pose[:, 2] - last["heading"])))
            turns.append(np.column_stack([np.abs(wheel_turn - true_turn), truth.pushed])[live])
        last["encoders"], last["heading"] = encoders, truth.robot_pose[:, 2].copy()
        goal = truth.scored != 0
        scored[live & (truth.scored > 0)] = True
        live[goal] = False  # the kick-off moved the robot: the trial ended before it
        believed = player.pose.pose
        off = np.linalg.norm(believed[:, :2] - truth.robot_pose[:, :2], axis=1)
        turned = np.abs(np.angle(np.exp(1j * (believed[:, 2] - truth.robot_pose[:, 2]))))
        worst[live] = np.maximum(worst[live], np.column_stack([off, turned])[live])
        errors.append(np.column_stack([off, turned])[live])

    steps = round(seconds / platform.description.control_period)
    hooks = LoopHooks(before=lambda loop: loop.steps >= steps or not live.any(), stepped=stepped)
    ControlLoop(platform, player, truth_perceiver(platform), hooks, first).run()
    error, pushed = np.concatenate(turns).T
    every = np.concatenate(errors)
    return {
        "mean_position": float(every[:, 0].mean()),
        "mean_heading": float(every[:, 1].mean()),
        "scored": int(scored.sum()),
        "trials": count,
        "position": float(np.median(worst[:, 0])),
        "heading": float(np.median(worst[:, 1])),
        "pushed_steps": int(pushed.sum()),
        "pushed_error": float(error[pushed > 0].mean()),
        "free_error": float(error[pushed == 0].mean()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=100, help="scenes of each kind (default 100)")
    parser.add_argument("--seed", type=int, default=0, help="scenes and platform (default 0)")
    parser.add_argument("--seconds", type=float, default=20.0, help="per trial (default 20)")
    args = parser.parse_args()
    players = {
        "walls": {"config": DEFAULT_BEHAVIOUR},
        "plain": {"config": EPISODE_BEHAVIOUR, "keep_on_pitch": False, "flank_check": False},
    }
    print(f"{args.n} wall and {args.n} corner scenes, seed {args.seed}, {args.seconds:g} s each")
    print(
        "player  scored   error a step, mean: position  heading   largest a trial, median:"
        " position  heading   wheel turn error a step: pushing (steps)  free"
    )
    for name, player_args in players.items():
        got = _play(player_args, args.n, args.seed, args.seconds)
        print(
            f"{name:6s}  {got['scored']:3d}/{got['trials']:<3d}"
            f"                    {got['mean_position']:.3f} m  {got['mean_heading']:.2f} rad"
            f"                         {got['position']:.3f} m  {got['heading']:.2f} rad"
            f"  {got['pushed_error']:.4f} rad ({got['pushed_steps']})"
            f"              {got['free_error']:.4f} rad"
        )


if __name__ == "__main__":
    main()
