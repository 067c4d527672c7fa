"""The control loop: sense, perceive, decide, act, the same on every platform.

Every runner of robots goes through :class:`ControlLoop`: ``linescan drive`` on a real Khepera,
the match runner, the search trials, the episodes generator, the opponent behind
``linescan serve-serial`` and the Gymnasium environment. One step is::

    observation ──perceive──▶ percept ──player.step──▶ request ──platform.step──▶ observation

What differs between the runners is what they record and where a script takes the wheels; they
say it through hooks, each called with the loop and the step's :class:`LoopStep`:

- ``before(loop)`` runs at the start of every step of :meth:`ControlLoop.run`, before the robots
  perceive; returning True ends the run (a trial's clock that has run out);
- ``command(loop, step)`` may replace the player's request (a scripted turn, a sweep);
- ``acted(loop, step)`` runs once the request is decided, before the platform moves (a log row,
  a match trace: the state the robots acted on);
- ``stepped(loop, step)`` runs after the platform moved; ``loop.observation`` is then the new
  observation (a tally over the new state, a progress bar).

A runner without a player (the Gymnasium environment, whose agent decides) calls
:meth:`ControlLoop.step` with the request itself.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from linescan.behaviour.player import Player
from linescan.errors import InputError
from linescan.representations.percept import Percept
from linescan.representations.robot import MotionRequest, Observation, Platform

__all__ = ["ControlLoop", "LoopHooks", "LoopStep", "Perceive"]

#: What turns an observation into the percept the player acts on: a
#: :class:`~linescan.control.perceiver.Perceiver`, or (in the simulator only) the true labels.
Perceive = Callable[[Observation], Percept]


@dataclass(frozen=True)
class LoopStep:
    """One control step as the hooks see it.

    Attributes
    ----------
    index : int
        Steps run before this one.
    observation : Observation
        What the robots sensed, and acted on.
    percept : Percept or None
        What the player acted on (None when the request came from outside the loop).
    request : MotionRequest
        What was, or is about to be, sent to the platform.
    """

    index: int
    observation: Observation
    percept: Percept | None
    request: MotionRequest


@dataclass(frozen=True)
class LoopHooks:
    """What a runner adds to the loop (see the module's description); each is optional."""

    before: Callable[[ControlLoop], bool] | None = None
    command: Callable[[ControlLoop, LoopStep], MotionRequest] | None = None
    acted: Callable[[ControlLoop, LoopStep], None] | None = None
    stepped: Callable[[ControlLoop, LoopStep], None] | None = None


class ControlLoop:
    """The robots of one platform, driven step by step by a player on what they perceive.

    Parameters
    ----------
    platform : Platform
        The robots (all of them are driven).
    player : Player, optional
        The behaviours; without one, :meth:`step` needs the request.
    perceive : callable, optional
        ``perceive(observation) -> Percept``; needed with a player.
    hooks : LoopHooks
        What the runner records or scripts.
    observation : Observation, optional
        The first observation (default ``platform.observe()``; a runner that just placed the
        robots passes what placing returned).

    Attributes
    ----------
    observation : Observation
        The latest observation: the one the next step acts on.
    steps : int
        Steps run so far.
    """

    def __init__(
        self,
        platform: Platform,
        player: Player | None = None,
        perceive: Perceive | None = None,
        hooks: LoopHooks = LoopHooks(),
        observation: Observation | None = None,
    ) -> None:
        if player is not None and perceive is None:
            raise InputError("a control loop with a player needs perceive")
        self.platform = platform
        self.player = player
        self.perceive = perceive
        self.hooks = hooks
        self.observation = platform.observe() if observation is None else observation
        self.steps = 0

    def decide(self, observation: Observation) -> tuple[Percept, MotionRequest]:
        """The percept of ``observation`` and the player's request on it (nothing moves)."""
        if self.player is None or self.perceive is None:
            raise InputError("this control loop has no player to decide")
        percept = self.perceive(observation)
        return percept, self.player.step(observation, percept)

    def step(self, request: MotionRequest | None = None) -> Observation:
        """Run one control step and return the new observation.

        Parameters
        ----------
        request : MotionRequest, optional
            The wheels' request; default: the player decides on :attr:`observation`.
        """
        percept = None
        if request is None:
            percept, request = self.decide(self.observation)
        now = LoopStep(self.steps, self.observation, percept, request)
        if self.hooks.command is not None:
            now = replace(now, request=self.hooks.command(self, now))
        if self.hooks.acted is not None:
            self.hooks.acted(self, now)
        self.observation = self.platform.step(now.request)
        self.steps += 1
        if self.hooks.stepped is not None:
            self.hooks.stepped(self, now)
        return self.observation

    def run(self, steps: int | None = None, duration: float | None = None) -> int:
        """Step until ``steps`` steps have run, the platform's clock reached ``duration`` seconds
        or the ``before`` hook said stop; the steps run in this call.

        Raises
        ------
        InputError
            With neither ``steps``, ``duration`` nor a ``before`` hook: the loop would not end.
        """
        if steps is None and duration is None and self.hooks.before is None:
            raise InputError("give steps or duration, or the loop never ends")
        start = self.steps
        while (steps is None or self.steps - start < steps) and (
            duration is None or self.observation.time < duration
        ):
            if self.hooks.before is not None and self.hooks.before(self):
                break
            self.step()
        return self.steps - start
