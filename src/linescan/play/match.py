"""Matches: the behaviours played in the simulator, many episodes side by side, and summarised.

A *condition* is what the behaviours are fed and whom they play: (a) the best recogniser's
percept, (b) the true labels (perfect perception), (c) ``fuzzy-v2`` (the paper's best), (d) the
best recogniser 1 v 1 against the same behaviours on their own camera, (e) as (a) with the ball
track (:mod:`linescan.modeling.ball_track`) steering the search, (f) as (a) with no ball model:
each frame judged alone, the ball known only while in view. An *episode* is one
match of ``duration`` simulated seconds from a random kick-off (after a goal, the rules'
kick-off). Every condition's episodes run as one batch on one
:class:`~linescan.platform.simulated.SimulatedPlatform`, so rendering, recognition and the
behaviours are one vectorised call per control step; chunks of episodes run in worker
processes. The same seed gives the same kick-offs in every condition (paired episodes).

Per episode, from the simulator's truth (the behaviours never see it): goals, own goals, time
to the first goal, collisions, time stuck, time to the first touch of the ball, and the search
time (how long the ball stays out of the camera's view, spell by spell).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import binom

from linescan.behaviour import BEHAVIOURS, DEFAULT_BEHAVIOUR, BehaviourConfig, Player
from linescan.cameras import camera_by_name
from linescan.control.perceiver import Perceiver
from linescan.errors import InputError
from linescan.evaluation.benchmark import Record
from linescan.evaluation.stats import CONFIDENCE, mean_sd, wilson_interval
from linescan.labels import Label
from linescan.modeling.ball_track import DEFAULT_BALL_TRACK, BallTrackConfig
from linescan.perception.base import Recogniser
from linescan.perception.registry import make_recogniser, resolve_method
from linescan.platform.simulated import KICKOFFS, SimulatedPlatform
from linescan.progress import Progress
from linescan.representations.percept import Percept
from linescan.representations.robot import Observation
from linescan.representations.trace import MatchTrace
from linescan.validation import as_count, as_number, as_seed
from linescan.world.config import DEFAULT_WORLD, WorldSpec, world_with_camera

__all__ = [
    "CONDITIONS",
    "DEFAULT_CONDITIONS",
    "TRUTH",
    "Condition",
    "EpisodeResults",
    "MatchConfig",
    "MatchStudy",
    "fitted_recogniser",
    "median_interval",
    "play_matches",
    "record_match",
    "run_match_study",
    "summarise_episodes",
]

#: The method name that feeds the behaviours the true labels (perfect perception).
TRUTH = "truth"

#: Bootstrap resamples for the interval of a mean, and their seed (a fixed figure).
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0


@dataclass(frozen=True)
class Condition:
    """What the behaviours are fed, and whether an opponent plays.

    Attributes
    ----------
    name : str
        Short name (``"a"`` … ``"e"``).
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
    """

    name: str
    title: str
    method: str
    opponent: bool = False
    ball_track: bool = False
    ball_memory: bool = True

    @property
    def robots_per_match(self) -> int:
        """1, or 2 with an opponent."""
        return 2 if self.opponent else 1


def _conditions(method: str) -> dict[str, Condition]:
    return {
        "a": Condition("a", f"{method} percept", method),
        "b": Condition("b", "true labels", TRUTH),
        "c": Condition("c", "fuzzy-v2 percept", "fuzzy-v2"),
        "d": Condition("d", f"{method}, 1 v 1", method, opponent=True),
        "e": Condition("e", f"{method} percept + ball track", method, ball_track=True),
        "f": Condition("f", f"{method} percept, no ball model", method, ball_memory=False),
    }


#: Condition names in the order tables list them.
CONDITIONS = ("a", "b", "c", "d", "e", "f")

#: The conditions ``linescan match`` plays unless told: (a)–(d); (e), the ball track, and (f),
#: no ball model, on request.
DEFAULT_CONDITIONS = ("a", "b", "c", "d")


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
        The recogniser of conditions (a) and (d); ``"best"`` resolves through the registry.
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

    episodes: int = 50
    duration: float = 120.0
    seed: int = 0
    method: str = "best"
    conditions: tuple[str, ...] = DEFAULT_CONDITIONS
    kickoff: str = "random"
    camera_seed: int = 0
    camera: str = "k213"
    chunk: int = 25
    workers: int = 2
    behaviour: BehaviourConfig = field(default_factory=lambda: DEFAULT_BEHAVIOUR)

    def __post_init__(self) -> None:
        as_count(self.episodes, "episodes", minimum=1)
        as_number(self.duration, "duration", minimum=0.0, strict=True)
        as_seed(self.seed, "seed")
        as_seed(self.camera_seed, "camera_seed")
        as_count(self.chunk, "chunk", minimum=1)
        as_count(self.workers, "workers", minimum=1)
        camera_by_name(self.camera)
        resolve_method(self.method)
        if self.kickoff not in KICKOFFS:
            raise InputError(f"kickoff must be one of {', '.join(KICKOFFS)}; got {self.kickoff!r}")
        unknown = [c for c in self.conditions if c not in CONDITIONS]
        if unknown or not self.conditions:
            raise InputError(
                f"conditions must be some of {', '.join(CONDITIONS)}; got {self.conditions!r}"
            )
        if not isinstance(self.behaviour, BehaviourConfig):
            raise InputError("behaviour must be a BehaviourConfig")

    @property
    def condition_list(self) -> tuple[Condition, ...]:
        """The conditions played, in order."""
        table = _conditions(resolve_method(self.method))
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
    behaviour_share : numpy.ndarray of float, shape (E, 4)
        Share of the control steps robot 0 spent in each behaviour (:data:`BEHAVIOURS`).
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
    from linescan.data.protocols import paper_train

    recogniser = make_recogniser(resolve_method(method))
    if recogniser.learns:
        train = paper_train(0, world=world)
        recogniser.fit(train.scanlines, train.labels, camera=train.camera)
    return recogniser


def _player_for(
    condition: Condition,
    platform: SimulatedPlatform,
    behaviour: BehaviourConfig,
    ball_track: BallTrackConfig | None,
) -> Player:
    """The player of a condition: its ball memory, and the ball track where it has one (the
    default filter unless ``ball_track`` is given)."""
    if ball_track is None and condition.ball_track:
        ball_track = DEFAULT_BALL_TRACK
    return Player(
        platform.description,
        platform.pitch,
        behaviour,
        ball_track=ball_track,
        ball_memory=condition.ball_memory,
    )


def _perceiver_of(recogniser: Recogniser | None, platform: SimulatedPlatform) -> Perceiver | None:
    """The recogniser in the platform's control loop (None for the true labels)."""
    return None if recogniser is None else Perceiver(recogniser, platform.description)


def _percept_of(
    perceive: Perceiver | None, observation: Observation, truth_labels: np.ndarray
) -> Percept:
    """What the player acts on: the recogniser's percept of the robots' frames (told each
    frame's turn rate where it reads one), or the true labels where there is no recogniser."""
    if perceive is None:
        return Percept.from_labels(truth_labels)
    return perceive(observation)


class _Tally:
    """The per-episode figures that need watching step by step (robot 0 of each match)."""

    def __init__(self, n_matches: int) -> None:
        self.touched_at = np.full(n_matches, np.nan)
        self.out_since = np.full(n_matches, np.nan)
        self.spell_sum = np.zeros(n_matches)
        self.spell_count = np.zeros(n_matches, dtype=np.int64)
        self.behaviour_steps = np.zeros((n_matches, len(BEHAVIOURS)))
        self.out_steps = np.zeros(n_matches)

    def add(self, time: float, in_view: np.ndarray, touched: np.ndarray, active: np.ndarray):
        self.touched_at = np.where(np.isnan(self.touched_at) & touched, time, self.touched_at)
        back = in_view & np.isfinite(self.out_since)
        self.spell_sum[back] += time - self.out_since[back]
        self.spell_count[back] += 1
        self.out_since = np.where(
            in_view, np.nan, np.where(np.isnan(self.out_since), time, self.out_since)
        )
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
    on_step: Callable[[SimulatedPlatform, Player, Percept], None] | None = None,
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
    player = _player_for(condition, platform, behaviour, ball_track)
    tally = _Tally(n_matches)
    steps = max(1, round(duration / platform.description.control_period))
    observation = platform.observe()
    perceive = _perceiver_of(recogniser, platform)
    first_robot = np.arange(n_matches) * k
    for _ in range(steps):
        percept = _percept_of(perceive, observation, platform.truth.labels)
        request = player.step(observation, percept)
        if on_step is not None:
            on_step(platform, player, percept)
        active = player.active[first_robot]
        observation = platform.step(request)
        truth = platform.truth
        in_view = (truth.labels[first_robot] == Label.BALL).any(axis=1)
        tally.add(truth.time, in_view, truth.last_touch == 0, active)
    truth = platform.truth
    collisions = truth.wall_collisions + truth.robot_collisions
    conceded = truth.score[:, 1]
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
) -> tuple[EpisodeResults, MatchTrace]:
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

    Returns
    -------
    EpisodeResults
        The one episode's figures.
    MatchTrace
        Its steps, in the field frame.
    """
    steps: dict[str, list] = {
        k: [] for k in ("t", "pose", "ball", "scan", "labels", "goals", "doing")
    }
    with Progress(quiet=quiet) as progress:
        bar = progress.add_task("simulated seconds", total=max(1, round(duration)))
        done = [0]

        def on_step(platform: SimulatedPlatform, player: Player, percept: Percept) -> None:
            truth = platform.truth
            steps["t"].append(truth.time)
            steps["pose"].append(truth.robot_pose)
            steps["ball"].append(truth.ball_xy[0])
            steps["scan"].append(platform.observe().scanline.copy())
            labels = percept.labels if percept.labels is not None else truth.labels
            steps["labels"].append(np.asarray(labels, dtype=np.int8).copy())
            steps["goals"].append(truth.score[0].copy())
            steps["doing"].append([BEHAVIOURS[a] for a in player.active])
            whole = int(truth.time)
            if whole > done[0]:
                progress.advance(bar, whole - done[0])
                done[0] = whole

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
    trace = MatchTrace(
        time=np.array(steps["t"]),
        robot_pose=np.array(steps["pose"]),
        ball_xy=np.array(steps["ball"]),
        scanlines=np.array(steps["scan"]),
        labels=np.array(steps["labels"]),
        goals=np.array(steps["goals"]),
        behaviour=np.array(steps["doing"], dtype=object),
    )
    return result, trace


def _chunk_seed(seed: int, chunk: int) -> int:
    # Each chunk of episodes its own stream, the same for every condition (paired episodes).
    return int(np.random.SeedSequence((seed, chunk)).generate_state(1)[0])


def _play_chunk(args: tuple[Condition, int, int, MatchConfig]) -> EpisodeResults:
    condition, chunk, size, config = args
    return play_matches(
        condition,
        size,
        config.duration,
        _chunk_seed(config.seed, chunk),
        kickoff=config.kickoff,
        camera_seed=config.camera_seed,
        behaviour=config.behaviour,
        world=world_with_camera(config.camera),
    )


@dataclass(frozen=True, eq=False)
class MatchStudy:
    """Every condition's episodes and their summary records.

    Attributes
    ----------
    config : MatchConfig
    results : tuple of EpisodeResults
        One per condition, in :attr:`MatchConfig.condition_list` order.
    records : list of Record
        The summaries (:func:`summarise_episodes`), as the benchmark's JSON records.
    """

    config: MatchConfig
    results: tuple[EpisodeResults, ...]
    records: list[Record]

    def find(self, condition: str, metric: str) -> Record | None:
        """The record of one condition's metric, or None."""
        for record in self.records:
            if record.dataset == f"match-{condition}" and record.metric == metric:
                return record
        return None


def run_match_study(config: MatchConfig | None = None, quiet: bool = False) -> MatchStudy:
    """Play every condition of ``config`` and summarise it.

    Parameters
    ----------
    config : MatchConfig, optional
        Default: 50 episodes of 120 s for conditions a–d, 2 worker processes.
    quiet : bool
        No progress bar.
    """
    config = config or MatchConfig()
    sizes = [
        min(config.chunk, config.episodes - start)
        for start in range(0, config.episodes, config.chunk)
    ]
    tasks = [
        (condition, chunk, size, config)
        for condition in config.condition_list
        for chunk, size in enumerate(sizes)
    ]
    with Progress(quiet=quiet) as progress:
        bar = progress.add_task("matches (batches of episodes)", total=len(tasks))
        if config.workers == 1 or len(tasks) == 1:
            parts = []
            for task in tasks:
                parts.append(_play_chunk(task))
                progress.advance(bar)
        else:
            with ProcessPoolExecutor(max_workers=min(config.workers, len(tasks))) as pool:
                parts = []
                for part in pool.map(_play_chunk, tasks):
                    parts.append(part)
                    progress.advance(bar)
    results = tuple(
        EpisodeResults.concatenate(parts[i * len(sizes) : (i + 1) * len(sizes)])
        for i in range(len(config.condition_list))
    )
    records = [r for result in results for r in summarise_episodes(result, config.seed)]
    return MatchStudy(config=config, results=results, records=records)


def median_interval(
    values: np.ndarray, confidence: float = CONFIDENCE
) -> tuple[float, float, float]:
    """Median with a distribution-free (order-statistic) interval; NaN counts as +inf.

    The interval is ``(x_(j), x_(k))`` with ``j, k`` the binomial(n, ½) quantiles that cover at
    least ``confidence``; an episode without the event (NaN: censored at its end) sorts last, so
    a median or bound beyond every observed time is infinite.

    Parameters
    ----------
    values : numpy.ndarray of float, shape (n,)

    Returns
    -------
    median, low, high : float
    """
    x = np.sort(np.where(np.isnan(values), np.inf, np.asarray(values, dtype=float)))
    n = x.size
    if n == 0:
        return math.nan, math.nan, math.nan
    median = float(np.median(x)) if np.isfinite(np.median(x)) else math.inf
    alpha = 1.0 - confidence
    low_rank = int(binom.ppf(alpha / 2.0, n, 0.5))
    high_rank = int(binom.ppf(1.0 - alpha / 2.0, n, 0.5))
    low = float(x[max(low_rank - 1, 0)])
    high = float(x[min(high_rank, n - 1)])
    return median, low, high


def _bootstrap_mean(values: np.ndarray, confidence: float = CONFIDENCE) -> tuple[float, float]:
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return math.nan, math.nan
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    means = x[rng.integers(0, x.size, size=(BOOTSTRAP_RESAMPLES, x.size))].mean(axis=1)
    tail = 100.0 * (1.0 - confidence) / 2.0
    low, high = np.percentile(means, [tail, 100.0 - tail])
    return float(low), float(high)


def _finite_or_none(value: float) -> float | None:
    return None if not math.isfinite(value) else value


def summarise_episodes(result: EpisodeResults, seed: int | None = None) -> list[Record]:
    """The summary records of one condition.

    Shares (``scoring_share``, ``own_goal_share``) are percent with Wilson intervals; means
    (``goals``, ``conceded``, ``collisions``, ``stuck_time``, ``search_time``) carry their sd and a
    bootstrap interval of the mean; medians (``first_goal``, ``time_to_ball``, seconds) an
    order-statistic interval (None for an infinite bound: more than half the episodes never
    reached it). ``goals_total`` and ``own_goals_total`` are counts.
    """
    cond = result.condition
    method = cond.method
    dataset = f"match-{cond.name}"
    n = len(result)
    records: list[Record] = []

    def share(metric: str, hits: np.ndarray) -> None:
        k = int(np.count_nonzero(hits))
        low, high = wilson_interval(k, n)
        records.append(
            Record(
                method,
                metric,
                dataset,
                seed,
                100.0 * k / n,
                100 * float(low),
                100 * float(high),
                n=n,
            )
        )

    def mean(metric: str, values: np.ndarray) -> None:
        stats = mean_sd(values)
        low, high = _bootstrap_mean(values)
        records.append(
            Record(method, metric, dataset, seed, stats.mean, low, high, sd=stats.sd, n=stats.n)
        )

    def median(metric: str, values: np.ndarray) -> None:
        centre, low, high = median_interval(values)
        records.append(
            Record(
                method,
                metric,
                dataset,
                seed,
                centre if math.isfinite(centre) else math.nan,
                _finite_or_none(low),
                _finite_or_none(high),
                n=n,
            )
        )

    mean("goals", result.goals)
    share("scoring_share", result.goals > 0)
    share("own_goal_share", result.own_goals > 0)
    records.append(
        Record(method, "goals_total", dataset, seed, float(result.goals.sum()), None, None, n=n)
    )
    records.append(
        Record(
            method, "own_goals_total", dataset, seed, float(result.own_goals.sum()), None, None, n=n
        )
    )
    median("first_goal", result.first_goal)
    if cond.opponent:
        mean("conceded", result.conceded)
    mean("collisions", result.collisions)
    mean("stuck_time", result.stuck_time)
    median("time_to_ball", result.time_to_ball)
    mean("search_time", result.search_time)
    for k, name in enumerate(BEHAVIOURS):
        mean(f"time_in_{name}", 100.0 * result.behaviour_share[:, k])
    return records
