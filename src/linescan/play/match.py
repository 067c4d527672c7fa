"""Matches: the behaviours played in the simulator, many episodes side by side.

A *condition* is what the behaviours are fed and whom they play (:data:`CONDITIONS`):
``percept``, the ``--method`` recogniser's percept (default ``best``); ``truth``, the true labels
(perfect perception); ``fuzzy-v2``, the paper's best system; ``1v1``, the ``--method`` percept
against the same behaviours on their own camera; ``track``, as ``percept`` with the ball track
(:mod:`linescan.modeling.ball_track`) steering the search; ``no-model``, as ``percept`` with no
ball model: each frame judged alone, the ball known only while in view; ``policy``, the shipped
learned policy (:mod:`linescan.behaviour.policy`, with its match noise) instead of the
behaviours, on the ``best`` percept it was trained on. An *episode* is one
match of ``duration`` simulated seconds from a random kick-off (after a goal, the rules'
kick-off). Every condition's episodes run as one batch on one
:class:`~linescan.platform.simulated.SimulatedPlatform` through the control loop
(:class:`~linescan.control.loop.ControlLoop`), so rendering, recognition and the behaviours are
one vectorised call per control step; chunks of episodes run in worker processes. The same seed
gives the same kick-offs in every condition (paired episodes).

Per episode, from the simulator's truth (the behaviours never see it): goals, own goals, time
to the first goal, collisions, time stuck, time to the first touch of the ball, and the search
time (how long the ball stays out of the camera's view, spell by spell).
:mod:`linescan.evaluation.match` summarises them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
from threadpoolctl import threadpool_limits

from linescan.allocator import keep_heap
from linescan.behaviour import BEHAVIOURS, DEFAULT_BEHAVIOUR, BehaviourConfig, Player
from linescan.behaviour.policy import MATCH_NOISE, PolicyPlayer, load_shipped_policy
from linescan.cameras import camera_by_name
from linescan.control.loop import ControlLoop, LoopHooks, LoopStep, Perceive
from linescan.control.perceiver import Perceiver
from linescan.data.protocols import paper_train
from linescan.errors import InputError
from linescan.labels import Label
from linescan.limits import LIMITS
from linescan.modeling.ball_track import DEFAULT_BALL_TRACK, BallTrackConfig
from linescan.perception.base import Recogniser
from linescan.perception.registry import make_recogniser, resolve_method
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.truth import truth_perceiver
from linescan.progress import Progress
from linescan.representations.percept import Percept
from linescan.validation import (
    Count,
    Instance,
    Number,
    Seed,
    check_fields,
    checked,
)
from linescan.world.config import DEFAULT_WORLD, WorldSpec, world_with_camera
from linescan.world.rules import KICKOFF_CHECK, goals_conceded

__all__ = [
    "CONDITIONS",
    "DEFAULT_CONDITIONS",
    "TRUTH",
    "Condition",
    "EpisodeResults",
    "MatchConfig",
    "chunk_seed",
    "chunk_sizes",
    "conditions_for",
    "fitted_recogniser",
    "map_in_workers",
    "perceiver_for",
    "play_matches",
    "play_study",
    "player_for",
]

_Task = TypeVar("_Task")
_Part = TypeVar("_Part")

#: The method name that feeds the behaviours the true labels (perfect perception).
TRUTH = "truth"


@dataclass(frozen=True)
class Condition:
    """What the behaviours are fed, and whether an opponent plays.

    Attributes
    ----------
    name : str
        Its name in :data:`CONDITIONS` (the command line's and the JSON records').
    title : str
        What it measures, for tables.
    method : str
        Recogniser name (``"best"`` resolves through the registry) or :data:`TRUTH`.
    opponent : bool
        1 v 1: a second robot runs the same behaviours on its own camera.
    ball_track : bool
        The player runs the ball filter (its track steers the search).
    ball_memory : bool
        The player keeps the ball's position across frames (``BallMemory``); False judges each
        frame alone.
    policy : bool
        The shipped learned policy plays (:class:`~linescan.behaviour.policy.PolicyPlayer`)
        instead of the behaviours.
    """

    name: str
    title: str
    method: str
    opponent: bool = False
    ball_track: bool = False
    ball_memory: bool = True
    policy: bool = False

    @property
    def robots_per_match(self) -> int:
        """1, or 2 with an opponent."""
        return 2 if self.opponent else 1


def conditions_for(method: str) -> dict[str, Condition]:
    """Every condition of :data:`CONDITIONS` with ``method`` as the percept's recogniser."""
    return {
        "percept": Condition("percept", f"{method} percept", method),
        "truth": Condition("truth", "true labels", TRUTH),
        "fuzzy-v2": Condition("fuzzy-v2", "fuzzy-v2 percept", "fuzzy-v2"),
        "1v1": Condition("1v1", f"{method}, 1 v 1", method, opponent=True),
        "track": Condition("track", f"{method} percept + ball track", method, ball_track=True),
        "no-model": Condition(
            "no-model", f"{method} percept, no ball model", method, ball_memory=False
        ),
        "policy": Condition(
            "policy", "learned policy, best percept", resolve_method("best"), policy=True
        ),
    }


#: Condition names in the order tables list them: the ``--method`` percept, the true labels,
#: the paper's best system, 1 v 1, the ball track, no ball model, the learned policy.
CONDITIONS = ("percept", "truth", "fuzzy-v2", "1v1", "track", "no-model", "policy")

#: The conditions ``linescan match`` plays unless told; ``track``, ``no-model`` and ``policy`` on
#: request.
DEFAULT_CONDITIONS = ("percept", "truth", "fuzzy-v2", "1v1")


@dataclass(frozen=True)
class MatchConfig:
    """What :func:`run_match_study` plays.

    Attributes
    ----------
    episodes : int
        Episodes per condition.
    duration : float
        Simulated seconds of each episode.
    seed : int
        Seed of the kick-offs, slip and sensor noise (shared by the conditions: paired).
    method : str
        The recogniser of the conditions ``percept``, ``1v1``, ``track`` and ``no-model``;
        ``"best"`` resolves through the registry.
    conditions : tuple of str
        Which of :data:`CONDITIONS` to play.
    kickoff : {"random", "rules"}
        The first kick-off of each episode.
    camera_seed : int
        The cameras' fixed pattern.
    camera : str
        The robots' line camera, a preset of :data:`linescan.cameras.CAMERAS` (the world's
        other numbers kept; :func:`linescan.world.world_with_camera`).
    chunk : int
        Episodes per batch (one platform, one process); the split is fixed, so the figures do
        not depend on ``workers``.
    workers : int
        Processes playing chunks side by side (1: in this process).
    behaviour : BehaviourConfig
        The behaviours' tunables.
    """

    episodes: int = checked(50, Count(1, LIMITS.max_episodes))
    duration: float = checked(
        120.0, Number(0.0, LIMITS.max_duration, above=True, meaning="linescan.limits.LIMITS")
    )
    seed: int = checked(0, Seed())
    method: str = "best"
    conditions: tuple[str, ...] = DEFAULT_CONDITIONS
    kickoff: str = checked("random", KICKOFF_CHECK)
    camera_seed: int = checked(0, Seed())
    camera: str = "k213"
    chunk: int = checked(25, Count(1))
    workers: int = checked(2, Count(1, LIMITS.max_processes))
    behaviour: BehaviourConfig = checked(DEFAULT_BEHAVIOUR, Instance(BehaviourConfig))

    def __post_init__(self) -> None:
        check_fields(self)
        camera_by_name(self.camera)
        resolve_method(self.method)
        unknown = [c for c in self.conditions if c not in CONDITIONS]
        if unknown or not self.conditions:
            raise InputError(
                f"conditions must be some of {', '.join(CONDITIONS)}; got {self.conditions!r}"
            )

    @property
    def condition_list(self) -> tuple[Condition, ...]:
        """The conditions played, in order."""
        table = conditions_for(resolve_method(self.method))
        return tuple(table[name] for name in CONDITIONS if name in self.conditions)


@dataclass(frozen=True, eq=False)
class EpisodeResults:
    """Per-episode figures of one condition (robot 0 of each match; E episodes).

    Attributes
    ----------
    condition : Condition
    duration : float
        Seconds each episode lasted.
    goals : numpy.ndarray of int, shape (E,)
        Goals robot 0's team scored (in the goal it attacks).
    conceded : numpy.ndarray of int, shape (E,)
        Goals into the goal robot 0 defends (own goals and, 1 v 1, the opponent's).
    own_goals : numpy.ndarray of int, shape (E,)
        Goals robot 0 put into the goal it defends.
    first_goal : numpy.ndarray of float, shape (E,)
        Seconds to robot 0's team's first goal; NaN with none.
    collisions : numpy.ndarray of int, shape (E,)
        Contacts robot 0 started with walls and the other robot.
    stuck_time : numpy.ndarray of float, shape (E,)
        Seconds robot 0 was stuck.
    time_to_ball : numpy.ndarray of float, shape (E,)
        Seconds to robot 0's first touch of the ball; NaN if it never touched it.
    search_time : numpy.ndarray of float, shape (E,)
        Mean length of robot 0's spells with the ball out of view, seconds (NaN with none
        ended).
    behaviour_share : numpy.ndarray of float, shape (E, len(BEHAVIOURS))
        Share of the control steps robot 0 spent in each behaviour (:data:`BEHAVIOURS`); zero
        for a learned policy, which runs none.
    out_of_view : numpy.ndarray of float, shape (E,)
        Share of the control steps with the ball out of robot 0's view.
    """

    condition: Condition
    duration: float
    goals: np.ndarray
    conceded: np.ndarray
    own_goals: np.ndarray
    first_goal: np.ndarray
    collisions: np.ndarray
    stuck_time: np.ndarray
    time_to_ball: np.ndarray
    search_time: np.ndarray
    behaviour_share: np.ndarray
    out_of_view: np.ndarray

    def __len__(self) -> int:
        return int(self.goals.shape[0])

    @classmethod
    def concatenate(cls, parts: Sequence[EpisodeResults]) -> EpisodeResults:
        """The episodes of several chunks of one condition, in order."""
        first = parts[0]
        arrays = {
            name: np.concatenate([getattr(p, name) for p in parts])
            for name in (
                "goals",
                "conceded",
                "own_goals",
                "first_goal",
                "collisions",
                "stuck_time",
                "time_to_ball",
                "search_time",
                "behaviour_share",
                "out_of_view",
            )
        }
        return cls(condition=first.condition, duration=first.duration, **arrays)


def fitted_recogniser(method: str, world: WorldSpec = DEFAULT_WORLD) -> Recogniser | None:
    """The recogniser a condition plays with, fitted on paper-train seed 0 rendered in ``world``
    (with its camera); None for truth."""
    if method == TRUTH:
        return None
    recogniser = make_recogniser(resolve_method(method))
    if recogniser.learns:
        train = paper_train(0, world=world)
        recogniser.fit(train.scanlines, train.labels, camera=train.camera)
    return recogniser


def player_for(
    condition: Condition,
    platform: SimulatedPlatform,
    behaviour: BehaviourConfig,
    ball_track: BallTrackConfig | None,
) -> Player | PolicyPlayer:
    """The player of a condition: its ball memory, and the ball track where it has one (the
    default filter unless ``ball_track`` is given); the shipped policy for ``policy``."""
    if condition.policy:
        policy = load_shipped_policy()
        return PolicyPlayer(
            platform.description, platform.pitch, policy, behaviour, MATCH_NOISE, platform.seed
        )
    if ball_track is None and condition.ball_track:
        ball_track = DEFAULT_BALL_TRACK
    return Player(
        platform.description,
        platform.pitch,
        behaviour,
        ball_track=ball_track,
        ball_memory=condition.ball_memory,
    )


def perceiver_for(recogniser: Recogniser | None, platform: SimulatedPlatform) -> Perceive:
    """What the player acts on: the recogniser's percept of the robots' frames (told each
    frame's turn rate where it reads one), or the true labels where there is no recogniser."""
    if recogniser is None:
        return truth_perceiver(platform)
    return Perceiver(recogniser, platform.description)


class _Tally:
    """The per-episode figures that need watching step by step (robot 0 of each match)."""

    def __init__(self, n_matches: int) -> None:
        self.touched_at = np.full(n_matches, np.nan)
        self.out_since = np.full(n_matches, np.nan)
        self.spell_sum = np.zeros(n_matches)
        self.spell_count = np.zeros(n_matches, dtype=np.int64)
        self.behaviour_steps = np.zeros((n_matches, len(BEHAVIOURS)))
        self.out_steps = np.zeros(n_matches)

    def add(self, time: float, in_view: np.ndarray, touched: np.ndarray, active: np.ndarray | None):
        self.touched_at = np.where(np.isnan(self.touched_at) & touched, time, self.touched_at)
        back = in_view & np.isfinite(self.out_since)
        self.spell_sum[back] += time - self.out_since[back]
        self.spell_count[back] += 1
        self.out_since = np.where(
            in_view, np.nan, np.where(np.isnan(self.out_since), time, self.out_since)
        )
        if active is not None:  # a learned policy runs no named behaviour
            self.behaviour_steps[np.arange(len(active)), active] += 1
        self.out_steps += ~in_view


def play_matches(
    condition: Condition,
    n_matches: int,
    duration: float,
    seed: int,
    *,
    kickoff: str = "random",
    camera_seed: int = 0,
    behaviour: BehaviourConfig = DEFAULT_BEHAVIOUR,
    recogniser: Recogniser | None = None,
    on_step: Callable[[SimulatedPlatform, Player | PolicyPlayer, Percept], None] | None = None,
    ball_track: BallTrackConfig | None = None,
    world: WorldSpec = DEFAULT_WORLD,
) -> EpisodeResults:
    """Play ``n_matches`` episodes of one condition as one batch.

    Parameters
    ----------
    condition : Condition
        What the behaviours are fed and whether an opponent plays.
    n_matches : int
        Episodes E, side by side.
    duration : float
        Simulated seconds.
    seed : int
        The platform's seed.
    kickoff, camera_seed
        As :class:`~linescan.platform.simulated.SimulatedPlatform`.
    behaviour : BehaviourConfig
        The behaviours' tunables.
    recogniser : Recogniser, optional
        A fitted recogniser for the condition's method (default: fitted here).
    on_step : callable, optional
        Called after every control step with the platform, the player and the percept the
        player acted on (to record a match).
    ball_track : BallTrackConfig, optional
        Run the ball filter in the player (its track steers the search); default: the default
        filter for a condition with ``ball_track``, none otherwise.
    world : WorldSpec
        The simulated world, its camera included (:func:`linescan.world.world_with_camera`).

    Returns
    -------
    EpisodeResults
    """
    if recogniser is None and condition.method != TRUTH:
        recogniser = fitted_recogniser(condition.method, world)
    k = condition.robots_per_match
    platform = SimulatedPlatform(
        n_matches, k, seed=seed, kickoff=kickoff, camera_seed=camera_seed, world=world
    )
    player = player_for(condition, platform, behaviour, ball_track)
    tally = _Tally(n_matches)
    steps = max(1, round(duration / platform.description.control_period))
    first_robot = np.arange(n_matches) * k

    def acted(loop: ControlLoop, now: LoopStep) -> None:
        if on_step is not None:
            on_step(platform, player, now.percept)

    def stepped(loop: ControlLoop, now: LoopStep) -> None:
        truth = platform.truth
        in_view = (truth.labels[first_robot] == Label.BALL).any(axis=1)
        active = None if player.active is None else player.active[first_robot]
        tally.add(truth.time, in_view, truth.last_touch == 0, active)

    hooks = LoopHooks(acted=acted, stepped=stepped)
    ControlLoop(platform, player, perceiver_for(recogniser, platform), hooks).run(steps=steps)
    truth = platform.truth
    collisions = truth.wall_collisions + truth.robot_collisions
    conceded = goals_conceded(truth.score, 0)
    return EpisodeResults(
        condition=condition,
        duration=steps * platform.description.control_period,
        goals=truth.score[:, 0].copy(),
        conceded=conceded.copy(),
        own_goals=truth.own_goals[:, 0].copy(),
        first_goal=truth.first_goal_time[:, 0].copy(),
        collisions=collisions[first_robot].copy(),
        stuck_time=truth.stuck_time[first_robot].copy(),
        time_to_ball=tally.touched_at,
        search_time=np.where(
            tally.spell_count > 0, tally.spell_sum / np.maximum(tally.spell_count, 1), np.nan
        ),
        behaviour_share=tally.behaviour_steps / steps,
        out_of_view=tally.out_steps / steps,
    )


def chunk_seed(seed: int, chunk: int) -> int:
    """The platform seed of chunk ``chunk`` of a study seeded ``seed``: each chunk of episodes
    its own stream, the same for every condition (and every pairing of a tournament), so that
    they start from the same scenes (paired episodes)."""
    return int(np.random.SeedSequence((seed, chunk)).generate_state(1)[0])


def chunk_sizes(episodes: int, chunk: int) -> list[int]:
    """The sizes of the chunks ``episodes`` episodes are played in: ``chunk`` each, the last
    what remains."""
    return [min(chunk, episodes - start) for start in range(0, episodes, chunk)]


def map_in_workers(
    play: Callable[[_Task], _Part], tasks: Sequence[_Task], workers: int, quiet: bool = False
) -> list[_Part]:
    """``[play(task) for task in tasks]``, in worker processes, with a progress bar of batches.

    Parameters
    ----------
    play : callable
        A module-level function (worker processes import it by name).
    tasks : sequence
        Its arguments, one batch of episodes each.
    workers : int
        Processes side by side (1, or a single task: in this process).
    quiet : bool
        No progress bar.
    """
    with Progress(quiet=quiet) as progress:
        bar = progress.add_task("matches (batches of episodes)", total=len(tasks))
        parts: list[_Part] = []
        if workers == 1 or len(tasks) == 1:
            for task in tasks:
                parts.append(play(task))
                progress.advance(bar)
        else:
            with ProcessPoolExecutor(
                max_workers=min(workers, len(tasks)), initializer=keep_heap
            ) as pool:
                for part in pool.map(play, tasks):
                    parts.append(part)
                    progress.advance(bar)
    return parts


def _play_chunk(args: tuple[Condition, int, int, MatchConfig]) -> EpisodeResults:
    condition, chunk, size, config = args
    # One BLAS thread a chunk: the recognisers' products are a few hundred rows, and beside the
    # other worker a second thread only spins (benchmarks/tournament.py measures it).
    with threadpool_limits(limits=1, user_api="blas"):
        return play_matches(
            condition,
            size,
            config.duration,
            chunk_seed(config.seed, chunk),
            kickoff=config.kickoff,
            camera_seed=config.camera_seed,
            behaviour=config.behaviour,
            world=world_with_camera(config.camera),
        )


def play_study(config: MatchConfig, quiet: bool = False) -> tuple[EpisodeResults, ...]:
    """Play every condition of ``config``, chunk by chunk in worker processes.

    Parameters
    ----------
    config : MatchConfig
    quiet : bool
        No progress bar.

    Returns
    -------
    tuple of EpisodeResults
        One per condition, in :attr:`MatchConfig.condition_list` order.
    """
    sizes = chunk_sizes(config.episodes, config.chunk)
    tasks = [
        (condition, chunk, size, config)
        for condition in config.condition_list
        for chunk, size in enumerate(sizes)
    ]
    parts = map_in_workers(_play_chunk, tasks, config.workers, quiet)
    return tuple(
        EpisodeResults.concatenate(parts[i * len(sizes) : (i + 1) * len(sizes)])
        for i in range(len(config.condition_list))
    )
