"""Controllers by name: what plays one team's robots in a tournament, and what it perceives with.

A controller is anything with the player's interface, batched over the R robots of its team:
``reset()`` and ``step(observation, percept) -> MotionRequest``
(:class:`~linescan.behaviour.player.Player`, :class:`~linescan.behaviour.chaser.Chaser`). Each
entry of :data:`CONTROLLERS` names one, how to build it and the recogniser it acts on
(``best`` resolves through the recogniser registry; :data:`~linescan.play.match.TRUTH` feeds it
the true labels). A new controller is one more entry: a :class:`ControllerSpec` whose ``build``
makes it from the robots' description, the pitch and the behaviours' tunables.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import Protocol

import numpy as np

from linescan.behaviour import DEFAULT_BEHAVIOUR, BehaviourConfig, Chaser, Player
from linescan.behaviour.policy import MATCH_NOISE, PolicyPlayer, load_shipped_policy
from linescan.control.loop import Perceive
from linescan.control.perceiver import Perceiver
from linescan.errors import InputError
from linescan.perception.base import Recogniser
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.match import TRUTH, fitted_recogniser
from linescan.play.truth import truth_perceiver
from linescan.representations.percept import Percept
from linescan.representations.robot import (
    MotionRequest,
    Observation,
    PitchDescription,
    RobotDescription,
)
from linescan.world.config import WorldSpec

__all__ = [
    "CONTROLLERS",
    "DEFAULT_PLAYERS",
    "Controller",
    "ControllerSpec",
    "Team",
    "build_team",
    "check_players",
    "controller_spec",
]


class Controller(Protocol):
    """What plays a team's R robots: the player's interface."""

    def reset(self) -> None:
        """Forget everything: the next observation starts a new match."""

    def step(self, observation: Observation, percept: Percept) -> MotionRequest:
        """The wheel speeds, shape (R, 2), for the R robots' observation and percept."""


@dataclass(frozen=True)
class ControllerSpec:
    """One entry of :data:`CONTROLLERS`.

    Attributes
    ----------
    name : str
        Its name (``--players``, the JSON records).
    title : str
        What it is, for tables.
    method : str
        The recogniser it perceives with (``"best"`` resolves through the registry), or
        :data:`~linescan.play.match.TRUTH` for the true labels.
    build : callable
        ``build(description, pitch, behaviour, seed) -> Controller``; ``seed`` seeds any draw
        the controller makes (the learned policy's match noise).
    """

    name: str
    title: str
    method: str
    build: Callable[[RobotDescription, PitchDescription, BehaviourConfig, int], Controller]


def _behaviours(
    description: RobotDescription, pitch: PitchDescription, behaviour: BehaviourConfig, seed: int
) -> Controller:
    return Player(description, pitch, behaviour)


def _chaser(
    description: RobotDescription, pitch: PitchDescription, behaviour: BehaviourConfig, seed: int
) -> Controller:
    return Chaser(description, behaviour)


def _policy(
    description: RobotDescription, pitch: PitchDescription, behaviour: BehaviourConfig, seed: int
) -> Controller:
    return PolicyPlayer(description, pitch, load_shipped_policy(), behaviour, MATCH_NOISE, seed)


#: The controllers by name, in the order tables list them.
CONTROLLERS: dict[str, ControllerSpec] = {
    spec.name: spec
    for spec in (
        ControllerSpec("behaviours-best", "the behaviours on best", "best", _behaviours),
        ControllerSpec("behaviours-truth", "the behaviours on the true labels", TRUTH, _behaviours),
        ControllerSpec("chaser", "the naive chaser on best", "best", _chaser),
        ControllerSpec("policy", "the learned policy on best", "best", _policy),
    )
}

#: The players ``linescan tournament`` pits against each other unless told.
DEFAULT_PLAYERS = ("behaviours-best", "behaviours-truth", "chaser", "policy")


def controller_spec(name: object, option: str = "players") -> ControllerSpec:
    """The entry of :data:`CONTROLLERS` called ``name``.

    Raises
    ------
    InputError
        On an unknown name, listing the known ones.
    """
    spec = CONTROLLERS.get(name) if isinstance(name, str) else None
    if spec is None:
        raise InputError(f"{option}: unknown controller {name!r}; known: {', '.join(CONTROLLERS)}")
    return spec


def check_players(players: object, option: str = "players") -> tuple[str, ...]:
    """Two or more distinct controller names of :data:`CONTROLLERS`, as a tuple.

    Raises
    ------
    InputError
        On something that is not a list of names, an unknown name (listing the known ones), a
        name given twice, or fewer than two.
    """
    if not isinstance(players, tuple | list):
        raise InputError(f"{option} must be a list of controller names; got {players!r}")
    for name in players:
        controller_spec(name, option)
    twice = [p for p in players if players.count(p) > 1]
    if twice:
        raise InputError(f"{option}: {twice[0]!r} is given more than once")
    if len(players) < 2:
        raise InputError(f"{option} must name at least two controllers; got {len(players)}")
    return tuple(players)


@lru_cache(maxsize=8)
def _recogniser(method: str, world: WorldSpec) -> Recogniser | None:
    # One fit per worker process and method: every batch it plays shares it.
    return fitted_recogniser(method, world)


@dataclass(frozen=True, eq=False)
class Team:
    """One team's robots of a platform, the controller that plays them and what it acts on.

    Attributes
    ----------
    name : str
        The controller's name in :data:`CONTROLLERS`.
    robots : numpy.ndarray of int, shape (R,)
        The team's robots on the platform, in the order the controller sees them.
    controller : Controller
        Batched over the R robots.
    perceive : callable
        ``perceive(observation) -> Percept`` of the R robots' observation: the controller's
        recogniser's percept of their frames, or their true labels.
    """

    name: str
    robots: np.ndarray
    controller: Controller
    perceive: Perceive


def build_team(
    name: str,
    platform: SimulatedPlatform,
    robots: np.ndarray,
    behaviour: BehaviourConfig = DEFAULT_BEHAVIOUR,
    team: int = 0,
) -> Team:
    """The controller called ``name`` and its perception, for some robots of ``platform``.

    Parameters
    ----------
    name : str
        A name of :data:`CONTROLLERS`.
    platform : SimulatedPlatform
        The robots' platform (its description, pitch and world; its truth for the true labels).
    robots : numpy.ndarray of int, shape (R,)
        The team's robots.
    behaviour : BehaviourConfig
        The behaviours' tunables (the chaser steers with them too).
    team : int
        The team's index: with the platform's seed, it seeds the controller's own draws.

    Raises
    ------
    InputError
        On an unknown name.
    """
    spec = controller_spec(name)
    robots = np.asarray(robots, dtype=np.int64)
    recogniser = _recogniser(spec.method, platform.world)
    perceive = (
        truth_perceiver(platform, robots)
        if recogniser is None
        else Perceiver(recogniser, platform.description)
    )
    seed = int(np.random.SeedSequence([platform.seed, team]).generate_state(1)[0])
    controller = spec.build(platform.description, platform.pitch, behaviour, seed)
    return Team(name, robots, controller, perceive)
