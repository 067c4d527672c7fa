"""A tournament: controllers against each other, 1 v 1, each team on its own cameras.

Every pairing of two controllers of :data:`~linescan.play.controllers.CONTROLLERS` plays the
same seeded episodes: 1 v 1 matches of ``duration`` simulated seconds from a random kick-off
(after a goal, the rules' kick-off). In a match robot 0 plays for team 0 (attacking +x) and
robot 1 for team 1; each step the batch of robots is split by team (:class:`TeamSplit`), and
each team's controller perceives only its own robots' frames, with its own recogniser, and
drives only them. All the matches of a batch run through one
:class:`~linescan.control.loop.ControlLoop` on one
:class:`~linescan.platform.simulated.SimulatedPlatform`; batches run in worker processes.

**Paired, and sides swapped.** The episodes are ``episodes / 2`` kick-offs each played twice:
in the first half of the episodes controller A plays team 0, in the second half the same
kick-offs (the same scenes) are played with the controllers exchanged, so that neither
controller always starts from the same place or attacks the same end. Both sides of a batch's
kick-offs play in the one batch (:func:`play_pairing` with ``both_sides``), which pays a control
step's fixed cost once. Every pairing plays the same kick-offs.

Per episode, from the platform's truth (the controllers never see it): the goals counted for
each controller's team (own goals count for the other team, as the rules have it:
:func:`~linescan.world.rules.credit_goals`) and each team's own goals.
:mod:`linescan.evaluation.tournament` tabulates them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import combinations

import numpy as np
from threadpoolctl import threadpool_limits

from linescan.behaviour import DEFAULT_BEHAVIOUR, BehaviourConfig
from linescan.control.loop import ControlLoop, LoopHooks, LoopStep
from linescan.errors import InputError
from linescan.limits import LIMITS
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.controllers import DEFAULT_PLAYERS, Team, build_team, check_players
from linescan.play.match import chunk_seed, chunk_sizes, map_in_workers
from linescan.representations.percept import Percept
from linescan.representations.robot import MotionRequest, Observation
from linescan.validation import Count, Instance, Number, Seed, as_count, check_fields, checked
from linescan.world.config import DEFAULT_WORLD, WorldSpec
from linescan.world.rules import KICKOFF_CHECK, MAX_ROBOTS_PER_MATCH

__all__ = [
    "PairingResults",
    "TeamPercepts",
    "TeamSplit",
    "TournamentConfig",
    "check_episodes",
    "play_pairing",
    "play_tournament",
]

#: Each team's percept, in the order of :attr:`TeamSplit.teams`: what the split's ``perceive``
#: gives the control loop and the loop hands back to its ``step``.
TeamPercepts = tuple[Percept, ...]
#: The per-episode arrays of :class:`PairingResults`.
_EPISODE_FIELDS = ("a_team", "kickoff", "goals_a", "goals_b", "own_goals_a", "own_goals_b")


def check_episodes(episodes: object, name: str = "episodes") -> int:
    """A tournament's episodes per pairing: an even count in ``2..LIMITS.max_episodes``.

    Raises
    ------
    InputError
        On anything else, naming ``name`` (each kick-off is played twice, sides swapped).
    """
    count = as_count(episodes, name, 2, LIMITS.max_episodes)
    if count % 2:
        raise InputError(
            f"{name} must be even (each kick-off is played with either controller as team 0);"
            f" got {count}"
        )
    return count


@dataclass(frozen=True)
class TournamentConfig:
    """What :func:`play_tournament` plays.

    Attributes
    ----------
    players : tuple of str
        Two or more distinct names of :data:`~linescan.play.controllers.CONTROLLERS`; every
        pairing of two plays.
    episodes : int
        Episodes per pairing, even: ``episodes / 2`` kick-offs, each played once with either
        controller as team 0.
    duration : float
        Simulated seconds of each episode.
    seed : int
        Seed of the kick-offs, slip and sensor noise (shared by the pairings: paired).
    kickoff : {"random", "rules"}
        The first kick-off of each episode.
    camera_seed : int
        The cameras' fixed pattern.
    chunk : int
        Kick-offs per batch (one platform, one process); the split is fixed, so the figures do
        not depend on ``workers``.
    workers : int
        Processes playing batches side by side (1: in this process).
    behaviour : BehaviourConfig
        The behaviours' tunables (the chaser steers with them too).
    """

    players: tuple[str, ...] = DEFAULT_PLAYERS
    episodes: int = 50
    duration: float = checked(
        120.0, Number(0.0, LIMITS.max_duration, above=True, meaning="linescan.limits.LIMITS")
    )
    seed: int = checked(0, Seed())
    kickoff: str = checked("random", KICKOFF_CHECK)
    camera_seed: int = checked(0, Seed())
    chunk: int = checked(25, Count(1))
    workers: int = checked(2, Count(1, LIMITS.max_processes))
    behaviour: BehaviourConfig = checked(DEFAULT_BEHAVIOUR, Instance(BehaviourConfig))

    def __post_init__(self) -> None:
        check_fields(self)
        check_players(self.players, "TournamentConfig.players")
        check_episodes(self.episodes, "TournamentConfig.episodes")

    @property
    def pairings(self) -> tuple[tuple[str, str], ...]:
        """Every pair of two players, in the order of :attr:`players`."""
        return tuple(combinations(self.players, 2))


@dataclass(frozen=True, eq=False)
class PairingResults:
    """Per-episode figures of one pairing, controller A against controller B (E episodes).

    Attributes
    ----------
    a, b : str
        The controllers' names.
    duration : float
        Seconds each episode lasted.
    a_team : numpy.ndarray of int, shape (E,)
        The team A played (0 attacks +x): 0 in the first half of the episodes, 1 in the second.
    kickoff : numpy.ndarray of int, shape (E,)
        The kick-off each episode started from: episodes ``i`` and ``i + E/2`` share one.
    goals_a, goals_b : numpy.ndarray of int, shape (E,)
        Goals counted for A's and B's team (the other team's own goals included).
    own_goals_a, own_goals_b : numpy.ndarray of int, shape (E,)
        Goals A's (B's) robot put into the goal its own team defends.
    """

    a: str
    b: str
    duration: float
    a_team: np.ndarray
    kickoff: np.ndarray
    goals_a: np.ndarray
    goals_b: np.ndarray
    own_goals_a: np.ndarray
    own_goals_b: np.ndarray

    def __len__(self) -> int:
        return int(self.goals_a.shape[0])

    def by_side(self) -> PairingResults:
        """The same episodes, those with A as team 0 first, each side in kick-off order."""
        order = np.lexsort((self.kickoff, self.a_team))
        arrays = {name: getattr(self, name)[order] for name in _EPISODE_FIELDS}
        return PairingResults(a=self.a, b=self.b, duration=self.duration, **arrays)

    @classmethod
    def concatenate(cls, parts: Sequence[PairingResults]) -> PairingResults:
        """The episodes of several batches of one pairing, in order."""
        first = parts[0]
        arrays = {
            name: np.concatenate([getattr(p, name) for p in parts]) for name in _EPISODE_FIELDS
        }
        return cls(a=first.a, b=first.b, duration=first.duration, **arrays)


class TeamSplit:
    """The player of a tournament's control loop: each team's robots to its own controller.

    The control loop calls :meth:`perceive` for its percept and hands it back to :meth:`step`;
    each team's controller sees only its own robots' observation
    (:meth:`~linescan.representations.robot.Observation.take`) and its own perception of it,
    and its wheel speeds go to its robots only.

    Parameters
    ----------
    teams : sequence of Team
        Whose robots together are all the platform's, each robot in one team.
    """

    def __init__(self, teams: Sequence[Team]) -> None:
        robots = np.concatenate([team.robots for team in teams])
        if np.unique(robots).size != robots.size or robots.size == 0:
            raise InputError("a team split needs each robot in exactly one team")
        if not np.array_equal(np.sort(robots), np.arange(robots.size)):
            raise InputError(f"a team split's teams must cover robots 0..{robots.size - 1}")
        self.teams = tuple(teams)
        self.n_robots = int(robots.size)

    def reset(self) -> None:
        """Reset every team's controller."""
        for team in self.teams:
            team.controller.reset()

    def perceive(self, observation: Observation) -> TeamPercepts:
        """Each team's percept of its own robots' frames."""
        return tuple(team.perceive(observation.take(team.robots)) for team in self.teams)

    def step(self, observation: Observation, percept: TeamPercepts) -> MotionRequest:
        """Each team's controller on its own robots; the wheel speeds of all, shape (B, 2)."""
        speeds = np.zeros((len(observation), 2))
        for team, seen in zip(self.teams, percept, strict=True):
            request = team.controller.step(observation.take(team.robots), seen)
            speeds[team.robots] = request.wheel_speeds
        return MotionRequest(speeds)


def play_pairing(
    a: str,
    b: str,
    n_matches: int,
    duration: float,
    seed: int,
    *,
    swapped: bool = False,
    both_sides: bool = False,
    kickoff: str = "random",
    camera_seed: int = 0,
    behaviour: BehaviourConfig = DEFAULT_BEHAVIOUR,
    world: WorldSpec = DEFAULT_WORLD,
    on_step: Callable[[SimulatedPlatform, TeamSplit, LoopStep], None] | None = None,
    blas_threads: int | None = 1,
) -> PairingResults:
    """Play ``n_matches`` 1 v 1 episodes of controller ``a`` against ``b`` as one batch.

    Parameters
    ----------
    a, b : str
        Names of :data:`~linescan.play.controllers.CONTROLLERS`.
    n_matches : int
        Episodes E, side by side (with ``both_sides``, kick-offs: 2E episodes).
    duration : float
        Simulated seconds.
    seed : int
        The platform's seed (its kick-offs, slip and noise).
    swapped : bool
        False: ``a`` plays team 0 (robot 0 of each match, attacking +x); True: team 1.
    both_sides : bool
        Play each kick-off twice in the one batch (2E episodes): in episodes ``0..E-1`` ``a``
        plays team 0, in ``E..2E-1`` the same kick-offs with ``a`` as team 1 (the slip and
        sensor noise are the batch's own streams). One batch of 2E pays a step's fixed cost
        once, where a batch and its swapped twin pay it twice (``benchmarks/tournament.py
        --scaling``). Not with ``swapped``.
    kickoff, camera_seed, world
        As :class:`~linescan.platform.simulated.SimulatedPlatform`.
    behaviour : BehaviourConfig
        The behaviours' tunables.
    on_step : callable, optional
        Called after every control step with the platform, the split and the loop's step.
    blas_threads : int or None
        BLAS threads while the batch plays; None leaves the library's own number. The
        recognisers' products are a few hundred rows: a second thread only waits on the first,
        spinning, which with worker processes on every core multiplies the CPU time
        (``benchmarks/tournament.py`` measures both).

    Returns
    -------
    PairingResults
    """
    if swapped and both_sides:
        raise InputError("play_pairing: both_sides plays either side already; not with swapped")
    k = MAX_ROBOTS_PER_MATCH
    total = 2 * n_matches if both_sides else n_matches
    platform = SimulatedPlatform(
        total, k, seed=seed, kickoff=kickoff, camera_seed=camera_seed, world=world
    )
    a_team = np.full(total, 1 if swapped else 0)
    if both_sides:
        a_team[n_matches:] = 1
        truth = platform.truth
        scene = truth.robot_pose.reshape(total, k, 3)[:n_matches], truth.ball_xy[:n_matches]
        platform.place(*scene, matches=np.arange(n_matches, total))
    robots = np.arange(total * k).reshape(total, k)
    on_team = [robots[np.arange(total), a_team], robots[np.arange(total), 1 - a_team]]
    # Each team in the order of the robots' team index, seeded by it (A's first when both).
    names, team_robots = ((b, a), on_team[::-1]) if swapped else ((a, b), on_team)
    split = TeamSplit(
        [
            build_team(name, platform, team, behaviour, index)
            for index, (name, team) in enumerate(zip(names, team_robots, strict=True))
        ]
    )

    def stepped(loop: ControlLoop, now: LoopStep) -> None:
        if on_step is not None:
            on_step(platform, split, now)

    hooks = LoopHooks(stepped=stepped)
    steps = max(1, round(duration / platform.description.control_period))
    loop = ControlLoop(platform, split, split.perceive, hooks)  # type: ignore[arg-type]
    with threadpool_limits(limits=blas_threads, user_api="blas"):
        loop.run(steps=steps)
    truth = platform.truth
    matches = np.arange(total)
    return PairingResults(
        a=a,
        b=b,
        duration=steps * platform.description.control_period,
        a_team=a_team,
        kickoff=matches % n_matches,
        goals_a=truth.score[matches, a_team],
        goals_b=truth.score[matches, 1 - a_team],
        own_goals_a=truth.own_goals[matches, a_team],
        own_goals_b=truth.own_goals[matches, 1 - a_team],
    )


#: One batch: the pairing, its chunk, its first kick-off, its size (kick-offs), the config.
_Task = tuple[tuple[str, str], int, int, int, TournamentConfig]


def _play_task(args: _Task) -> PairingResults:
    (a, b), chunk, first, size, config = args
    part = play_pairing(
        a,
        b,
        size,
        config.duration,
        chunk_seed(config.seed, chunk),
        both_sides=True,
        kickoff=config.kickoff,
        camera_seed=config.camera_seed,
        behaviour=config.behaviour,
    )
    # Number the kick-offs across the batches.
    return PairingResults(**{**vars(part), "kickoff": part.kickoff + first})


def play_tournament(config: TournamentConfig, quiet: bool = False) -> tuple[PairingResults, ...]:
    """Play every pairing of ``config``, batch by batch in worker processes.

    Parameters
    ----------
    config : TournamentConfig
    quiet : bool
        No progress bar.

    Returns
    -------
    tuple of PairingResults
        One per pairing, in :attr:`TournamentConfig.pairings` order; in each, the episodes with
        A as team 0 first, then the same kick-offs with A as team 1.
    """
    sizes = chunk_sizes(config.episodes // 2, config.chunk)
    starts = np.cumsum([0, *sizes])
    tasks = [
        (pairing, chunk, int(starts[chunk]), size, config)
        for pairing in config.pairings
        for chunk, size in enumerate(sizes)
    ]
    parts = map_in_workers(_play_task, tasks, config.workers, quiet)
    per = len(sizes)
    return tuple(
        PairingResults.concatenate(parts[i * per : (i + 1) * per]).by_side()
        for i in range(len(config.pairings))
    )
