"""A simulated match behind a virtual Khepera: what ``linescan serve-serial`` runs.

:class:`VirtualMatch` puts robot 0 of a :class:`~linescan.platform.simulated.SimulatedPlatform`
behind a :class:`~linescan.platform.khepera.virtual.VirtualKhepera`, so a client on the
pseudo-terminal plays it; the opponent, if any, is driven here. A :class:`MatchRecorder` keeps
the simulator's truth of every step (poses, ball, score, each pixel's true class), so that the
frames the client saw can be scored afterwards with ``linescan evaluate`` (:meth:`save_truth`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from linescan.behaviour.player import BEHAVIOURS, Player
from linescan.control.loop import ControlLoop
from linescan.control.perceiver import Perceiver
from linescan.data.frames import FrameSet
from linescan.data.io import save_npz
from linescan.errors import InputError
from linescan.perception.base import Recogniser
from linescan.platform.khepera.virtual import VirtualKhepera
from linescan.platform.simulated import SimulatedPlatform
from linescan.representations.robot import Observation
from linescan.representations.trace import MatchTrace

__all__ = ["OPPONENTS", "MatchRecorder", "VirtualMatch"]

#: Who plays against the client's robot: nobody (an empty goal), a robot standing still, or the
#: behaviours with the given recogniser.
OPPONENTS = ("none", "still", "behaviours")


class MatchRecorder:
    """The simulator's truth after every step of a match (for scoring, never for a controller)."""

    def __init__(self, platform: SimulatedPlatform) -> None:
        self.platform = platform
        self.rows: dict[str, list[np.ndarray]] = {}
        self.record()

    def record(self, observation: Observation | None = None) -> None:
        """Keep the truth of the platform's latest step."""
        truth = self.platform.truth
        row = {
            "time": np.asarray(truth.time),
            "robot_pose": truth.robot_pose,
            "ball_xy": truth.ball_xy[0],
            "scanlines": self.platform.observe().scanline,
            "labels": truth.labels,
            "score": truth.score[0],
        }
        for name, value in row.items():
            self.rows.setdefault(name, []).append(np.array(value))

    #: The arrays :meth:`arrays` returns.
    TRUTH = ("time", "robot_pose", "ball_xy", "scanlines", "labels", "score")

    def arrays(self) -> dict[str, np.ndarray]:
        """Every step's truth: ``time`` (T,), ``robot_pose`` (T, K, 3) in the field frame,
        ``ball_xy`` (T, 2), ``scanlines`` and ``labels`` (T, K, 64), ``score`` (T, 2)."""
        return {name: np.stack(self.rows[name]) for name in self.TRUTH}

    def frames(self, robot: int = 0) -> FrameSet:
        """The frames robot ``robot`` saw, with their true labels, poses and the ball."""
        arrays = self.arrays()
        return FrameSet(
            arrays["scanlines"][:, robot],
            labels=arrays["labels"][:, robot],
            robot_pose=arrays["robot_pose"][:, robot],
            ball_xy=arrays["ball_xy"],
            meta={"generator": "linescan serve-serial", "seed": self.platform.seed},
        )


class VirtualMatch:
    """One simulated match whose robot 0 answers the Khepera protocol on a pseudo-terminal.

    Parameters
    ----------
    seed : int
        The simulator's seed (kick-offs, slip, sensor noise).
    opponent : {"none", "still", "behaviours"}
        See :data:`OPPONENTS`.
    recogniser : Recogniser, optional
        The opponent's, fitted (needed for ``"behaviours"``).
    kickoff : {"rules", "random"}
        The first kick-off.
    real_time, baud_rate, link
        As :class:`~linescan.platform.khepera.virtual.VirtualKhepera`.
    keep_truth : bool
        Keep the simulator's truth of every step (:attr:`recorder`), for :meth:`save_truth` and
        :meth:`trace`; off, nothing grows with the match (hours of serving in flat memory).
    """

    def __init__(
        self,
        *,
        seed: int = 0,
        opponent: str = "none",
        recogniser: Recogniser | None = None,
        kickoff: str = "rules",
        real_time: bool = False,
        baud_rate: int | None = None,
        link: str | Path | None = None,
        keep_truth: bool = True,
    ) -> None:
        if opponent not in OPPONENTS:
            raise InputError(f"opponent must be one of {', '.join(OPPONENTS)}; got {opponent!r}")
        if opponent == "behaviours" and recogniser is None:
            raise InputError("the behaviours opponent needs a recogniser")
        robots = 1 if opponent == "none" else 2
        self.platform = SimulatedPlatform(1, robots, seed=seed, kickoff=kickoff)
        self.opponent = opponent
        self.recogniser = recogniser
        # The opponent's control loop: its own frames (told its turn rate where the recogniser
        # reads one) and the behaviours. The client's requests set the pace, so the loop only
        # decides: the virtual robot steps the platform.
        self.loop = (
            ControlLoop(
                self.platform,
                Player(self.platform.description, self.platform.pitch),
                Perceiver(recogniser, self.platform.description),
            )
            if opponent == "behaviours"
            else None
        )
        if recogniser is not None:
            # Compile the recogniser's kernels now, not while a client waits for an answer.
            recogniser.predict(self.platform.observe().scanline, camera=self.platform.description)
        self.recorder = MatchRecorder(self.platform) if keep_truth else None
        self.stop_time: float | None = None
        self.virtual = VirtualKhepera(
            self.platform,
            real_time=real_time,
            baud_rate=baud_rate,
            link=link,
            others=self._opponent_speeds if robots > 1 else None,
            on_step=self._stepped,
        )

    @property
    def port(self) -> str:
        """The pseudo-terminal a client opens."""
        return self.virtual.port

    def _opponent_speeds(self, observation: Observation) -> np.ndarray:
        """Robot 1's wheel speeds, shape (1, 2): still, or the behaviours on its own sensors."""
        if self.loop is None:
            return np.zeros((1, 2))
        own = Observation(
            time=observation.time,
            scanline=observation.scanline[1:],
            proximity=observation.proximity[1:],
            encoders=observation.encoders[1:],
            placement=observation.placement[1:],
        )
        _, request = self.loop.decide(own)
        if self.recorder is not None:
            self.recorder.rows.setdefault("opponent_behaviour", []).append(
                self.loop.player.active[0]
            )
        return request.checked(1, self.platform.description.max_wheel_speed)

    def _stepped(self, observation: Observation) -> None:
        if self.recorder is not None:
            self.recorder.record(observation)
        if self.stop_time is not None and observation.time >= self.stop_time - 1e-9:
            self.virtual.finish()

    def serve(self, duration: float | None = None) -> None:
        """Answer the client until :meth:`stop`, or until the match clock has reached ``duration``
        and the client asks for one more step (its reads of the last state are answered)."""
        self.stop_time = duration
        self.virtual.serve()

    def stop(self) -> None:
        """Make :meth:`serve` return."""
        self.virtual.stop()

    @property
    def score(self) -> tuple[int, int]:
        """Goals of the client's team (attacking +x) and of the other."""
        left, right = self.platform.truth.score[0].tolist()
        return left, right

    def summary(self) -> str:
        """Steps, the match clock, the score and what the client sent."""
        truth = self.platform.truth
        ours, theirs = self.score
        return (
            f"{self.virtual.steps} steps, {truth.time:.2f} s of match; score {ours} : {theirs} "
            f"(own goals {truth.own_goals[0, 0]} : {truth.own_goals[0, 1]}); "
            f"{self.virtual.commands} commands, {self.virtual.rejected} refused"
        )

    def trace(self) -> MatchTrace:
        """The match for the match view (:mod:`linescan.figures.match`): poses, ball, frames and
        score of every step. The pixels are tinted by the simulator's true classes (the client's
        percept does not come back over the line); robot 0's behaviour is ``"serial client"``."""
        arrays = self._recorded().arrays()
        steps = len(arrays["time"])
        behaviour = np.full((steps, self.platform.n_robots), "serial client", dtype=object)
        if self.opponent == "still":
            behaviour[:, 1] = "still"
        elif self.opponent == "behaviours":
            active = self.recorder.rows.get("opponent_behaviour", [])
            names = [BEHAVIOURS[int(code)] for code in active]
            behaviour[: len(names), 1] = names
        return MatchTrace(
            time=arrays["time"],
            robot_pose=arrays["robot_pose"],
            ball_xy=arrays["ball_xy"],
            scanlines=arrays["scanlines"],
            labels=arrays["labels"],
            goals=arrays["score"],
            behaviour=behaviour,
        )

    def save_truth(self, path: str | Path) -> None:
        """Write the frames robot 0 saw with the simulator's truth, for ``linescan evaluate``."""
        save_npz(self._recorded().frames(0), path)

    def _recorded(self) -> MatchRecorder:
        if self.recorder is None:
            raise InputError("this match keeps no truth (keep_truth=False)")
        return self.recorder

    def close(self) -> None:
        """Close the pseudo-terminal."""
        self.virtual.close()

    def __enter__(self) -> VirtualMatch:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
