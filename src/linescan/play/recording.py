"""One match recorded step by step for the match view (``linescan play``, the situation trials).

:func:`record_match` plays one match of a condition through
:func:`~linescan.play.match.play_matches` and keeps its steps with a :class:`TraceRecorder`, the
one recorder of a match's steps (the truth, the frames and their labels, what each robot did),
as a :class:`~linescan.representations.trace.MatchTrace`.
"""

from __future__ import annotations

import numpy as np

from linescan.behaviour import BEHAVIOURS, DEFAULT_BEHAVIOUR, BehaviourConfig, Player
from linescan.behaviour.policy import PolicyPlayer
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.match import Condition, EpisodeResults, play_matches
from linescan.progress import Progress
from linescan.representations.percept import Percept
from linescan.representations.trace import MatchTrace
from linescan.world.config import DEFAULT_WORLD, WorldSpec

__all__ = ["TraceRecorder", "record_match"]


def record_match(
    condition: Condition,
    duration: float,
    seed: int,
    *,
    kickoff: str = "rules",
    camera_seed: int = 0,
    behaviour: BehaviourConfig = DEFAULT_BEHAVIOUR,
    quiet: bool = False,
    world: WorldSpec = DEFAULT_WORLD,
    keep_trace: bool = True,
) -> tuple[EpisodeResults, MatchTrace | None]:
    """Play one match and record it step by step for the match view.

    Parameters
    ----------
    condition : Condition
        What the behaviours are fed and whether an opponent plays.
    duration : float
        Simulated seconds.
    seed : int
        The platform's seed.
    kickoff, camera_seed, behaviour, world
        As :func:`play_matches`.
    quiet : bool
        No progress bar (it counts simulated seconds).
    keep_trace : bool
        Record the steps; without, the match keeps only its figures (memory that does not grow
        with the duration) and no trace is returned.

    Returns
    -------
    EpisodeResults
        The one episode's figures.
    MatchTrace or None
        Its steps, in the field frame (None without ``keep_trace``).
    """
    recorder = TraceRecorder()
    with Progress(quiet=quiet) as progress:
        bar = progress.add_task("simulated seconds", total=max(1, round(duration)))
        done = [0]

        def on_step(
            platform: SimulatedPlatform, player: Player | PolicyPlayer, percept: Percept
        ) -> None:
            truth = platform.truth
            whole = int(truth.time)
            if whole > done[0]:
                progress.advance(bar, whole - done[0])
                done[0] = whole
            if keep_trace:
                recorder.add(platform, player, percept)

        result = play_matches(
            condition,
            1,
            duration,
            seed,
            kickoff=kickoff,
            camera_seed=camera_seed,
            behaviour=behaviour,
            on_step=on_step,
            world=world,
        )
    return result, recorder.trace() if keep_trace else None


class TraceRecorder:
    """Match 0's steps for the match view (:class:`~linescan.representations.trace.MatchTrace`),
    one call of :meth:`add` a control step.

    Parameters
    ----------
    robots : slice
        The rows of the platform's robots to keep: all of them (one match, with its opponent),
        or ``slice(0, 1)`` for the first of a batch of one-robot matches.
    """

    def __init__(self, robots: slice = slice(None)) -> None:
        self.robots = robots
        self.steps: dict[str, list] = {
            k: [] for k in ("t", "pose", "ball", "scan", "labels", "goals", "doing")
        }

    def add(
        self, platform: SimulatedPlatform, player: Player | PolicyPlayer, percept: Percept
    ) -> None:
        """Keep this step: the truth, the frames and their labels, and what each robot did."""
        truth, rows = platform.truth, self.robots
        self.steps["t"].append(truth.time)
        self.steps["pose"].append(truth.robot_pose[rows])
        self.steps["ball"].append(truth.ball_xy[0])
        self.steps["scan"].append(platform.observe().scanline[rows].copy())
        labels = percept.labels if percept.labels is not None else truth.labels
        self.steps["labels"].append(np.asarray(labels[rows], dtype=np.int8).copy())
        self.steps["goals"].append(truth.score[0].copy())
        if player.active is None:  # a learned policy runs no named behaviour
            self.steps["doing"].append(["policy"] * len(truth.robot_pose[rows]))
        else:
            self.steps["doing"].append([BEHAVIOURS[a] for a in player.active[rows]])

    def trace(self) -> MatchTrace:
        """The steps kept, as one trace."""
        s = self.steps
        return MatchTrace(
            time=np.array(s["t"]),
            robot_pose=np.array(s["pose"]),
            ball_xy=np.array(s["ball"]),
            scanlines=np.array(s["scan"]),
            labels=np.array(s["labels"]),
            goals=np.array(s["goals"]),
            behaviour=np.array(s["doing"], dtype=object),
        )
