"""The benchmark: the paper's Table 2 reproduced on simulated data, and any labelled set scored.

:func:`run_benchmark` generates ``paper-train`` and ``paper-test`` for each seed and one
``large-test``, fits every recogniser on ``paper-train``, scores it, and returns every figure as
a :class:`Record` (``method``, ``metric``, ``dataset``, ``seed``, ``value``, ``low``, ``high``).
Then, for each other line camera of :attr:`BenchmarkConfig.cameras`, the paper's methods and the
recommended ones are fitted on ``paper-train`` and scored on a ``large-test`` both rendered with
that camera (datasets ``camera:NAME``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field

import numpy as np

from linescan.cameras import camera_by_name
from linescan.data.frames import FrameSet
from linescan.data.protocols import large_test, opponent_test, paper_test, paper_train
from linescan.errors import InputError
from linescan.evaluation.metrics import (
    FrameScores,
    Metric,
    failure_modes,
    score_frames,
    summarise,
)
from linescan.evaluation.stats import mean_sd, paired_loss
from linescan.labels import DistanceClass, Label, distance_class
from linescan.limits import LIMITS
from linescan.optics import pixel_angles
from linescan.paper import PAPER_METHODS, TABLE_2, TABLE_2_METRICS
from linescan.perception.base import Recogniser
from linescan.perception.distance import attach_ball_distance
from linescan.perception.registry import BEST_METHOD, RECOGNISERS, make_recogniser
from linescan.progress import Progress
from linescan.representations.percept import Percept
from linescan.validation import as_count, as_seed
from linescan.world import (
    DEFAULT_WORLD,
    WorldSpec,
    camera_position,
    trace,
    world_with_camera,
)

__all__ = [
    "CAMERA_METHODS",
    "CAMERA_SET_FRAMES",
    "PAPER_TABLE2",
    "TABLE2_METRICS",
    "BenchmarkConfig",
    "BenchmarkResult",
    "Record",
    "breakdown",
    "fit_recogniser",
    "predict_set",
    "run_benchmark",
    "score_set",
    "sees_cut_corner",
]

#: The three rows of the paper's Table 2, in its order.
TABLE2_METRICS = TABLE_2_METRICS

#: The paper's Table 2 (percent), by metric and method (:data:`linescan.paper.TABLE_2`).
PAPER_TABLE2 = TABLE_2

#: The methods scored on the other cameras: the paper's six, the neuro-fuzzy system and the
#: recommended one (``best``).
CAMERA_METHODS = (*PAPER_METHODS, "neuro-fuzzy", BEST_METHOD)

#: Most frames of each other camera's large-test (fewer when ``large_n`` is smaller).
CAMERA_SET_FRAMES = 3000


@dataclass(frozen=True)
class BenchmarkConfig:
    """What :func:`run_benchmark` runs.

    Attributes
    ----------
    seeds : tuple of int
        Seeds of the ``paper-train`` / ``paper-test`` pairs (the paper's protocol, repeated).
    large_n : int
        Frames of ``large-test`` (0 leaves it out).
    large_seed : int
        Seed of ``large-test``, apart from the paper-test seeds so that no set repeats another.
    methods : tuple of str
        Recogniser names (:data:`~linescan.perception.registry.RECOGNISERS`).
    camera_seed : int
        The camera (fixed-pattern noise) every set is taken with.
    opponents : bool
        Also score the seed-0 fits on ``opponent-test`` of large-test's seed and size: the same
        scenes with an opponent robot in half of them (needs ``large_n`` > 0).
    cameras : tuple of str
        Other line cameras (:data:`linescan.cameras.CAMERAS`) to score the methods of
        :data:`CAMERA_METHODS` (those among ``methods``) on: each fitted on ``paper-train`` of
        the first seed and scored on a large-test of ``min(large_n, CAMERA_SET_FRAMES)``
        frames (large-test's seed), both rendered with the camera (needs ``large_n`` > 0).
    workers : int
        Processes that fit the learning methods on each seed's ``paper-train`` side by side
        (1: all in this process). The figures do not depend on it: every fit is seeded.
    """

    seeds: tuple[int, ...] = tuple(range(10))
    large_n: int = 10_000
    large_seed: int = 1000
    methods: tuple[str, ...] = tuple(RECOGNISERS)
    camera_seed: int = 0
    opponents: bool = True
    cameras: tuple[str, ...] = ("tsl1401", "tsl3301")
    workers: int = 2

    def __post_init__(self) -> None:
        as_count(self.workers, "workers", minimum=1)
        as_count(len(self.seeds), "the number of seeds", minimum=1, maximum=LIMITS.max_seeds)
        for seed in (*self.seeds, self.large_seed, self.camera_seed):
            as_seed(seed, "a benchmark seed")
        as_count(self.large_n, "the large-test size large_n")
        unknown = [m for m in self.methods if m not in RECOGNISERS]
        if unknown:
            raise InputError(
                f"unknown method(s) {unknown}; known methods: {', '.join(RECOGNISERS)}"
            )
        if not self.methods:
            raise InputError("the benchmark needs at least one method")
        for name in self.cameras:
            camera_by_name(name)

    @property
    def camera_methods(self) -> tuple[str, ...]:
        """The methods scored on the other cameras: those of :data:`CAMERA_METHODS` run."""
        return tuple(m for m in self.methods if m in CAMERA_METHODS)

    @property
    def camera_frames(self) -> int:
        """Frames of each other camera's large-test (0: no camera section)."""
        if not (self.cameras and self.camera_methods):
            return 0
        return min(self.large_n, CAMERA_SET_FRAMES)


@dataclass(frozen=True)
class Record:
    """One figure, as ``--json`` writes it.

    Attributes
    ----------
    method, metric, dataset : str
        E.g. ``"fuzzy-v2"``, ``"ball_location"``, ``"paper-test"``. ``dataset`` is
        ``"large-test:GROUP"`` for the breakdown of large-test by scene (:func:`breakdown`),
        ``method`` is ``"true-extents"`` for the distance estimator's figures on large-test's true
        ball extents. ``dataset`` is also
        ``"opponent-test"`` (with ``METRIC_loss`` records: large-test minus opponent-test over
        the same scenes, in points, with the paired interval), ``"opponent-test:robot"`` for
        its frames with a robot in view, ``"camera:NAME"`` for the large-test rendered with
        another line camera (:attr:`BenchmarkConfig.cameras`), and ``"paper"`` for the
        paper's own Table 2.
    seed : int or None
        The data set's seed; None for a mean over seeds and for the paper's figures.
    value : float
        Percent.
    low, high : float or None
        The 95 % Wilson interval (percent) of a single set; for a mean over seeds, mean ± sd.
    sd : float or None
        For a mean over seeds, the sample standard deviation; None otherwise.
    n : int or None
        Frames (or pixels) the figure is over; for a mean, the number of seeds.
    """

    method: str
    metric: str
    dataset: str
    seed: int | None
    value: float
    low: float | None
    high: float | None
    sd: float | None = None
    n: int | None = None

    def to_dict(self) -> dict[str, object]:
        """JSON-ready, NaN written as None."""
        out = asdict(self)
        return {k: (None if isinstance(v, float) and np.isnan(v) else v) for k, v in out.items()}


def _records(
    metrics: Iterable[Metric], method: str, dataset: str, seed: int | None
) -> list[Record]:
    return [Record(method, m.name, dataset, seed, m.value, m.low, m.high, n=m.n) for m in metrics]


def _truth(frames: FrameSet) -> dict[str, object]:
    if frames.labels is None:
        raise InputError("the frames carry no labels: they can be predicted but not scored")
    truth: dict[str, object] = {
        "true_labels": frames.labels,
        "true_ball_extent": frames.ball_extent,
        "true_goal_extent": frames.goal_extent,
    }
    if frames.ball_distance is not None:
        truth["true_distance_class"] = distance_class(frames.ball_distance)
        truth["true_ball_distance"] = frames.ball_distance
    return truth


def score_set(frames: FrameSet, percept: Percept) -> FrameScores:
    """Judge a percept of labelled frames, using whatever truth the frames carry.

    Raises
    ------
    InputError
        When the frames have no labels, or the percept is of another camera's pixels.
    """
    if percept.camera != frames.camera:
        raise InputError(
            f"the percept counts the pixels of camera {percept.camera.describe()}, the frames"
            f" are of {frames.camera.describe()}"
        )
    return score_frames(percept=percept, **_truth(frames))


def predict_set(recogniser: Recogniser, frames: FrameSet) -> Percept:
    """A recogniser's percept of a set of frames: a recogniser that reads the turn rate
    (``turn_input``, ``pixelnet-motion``) is given each frame's (the simulator's, which a robot's
    encoders measure), the others the frames' camera.

    Parameters
    ----------
    recogniser : Recogniser
        Fitted.
    frames : FrameSet

    Returns
    -------
    Percept
    """
    if getattr(recogniser, "turn_input", False) and frames.turn_rate is not None:
        return recogniser.predict_turning(frames.scanlines, frames.turn_rate, camera=frames.camera)
    return recogniser.predict(frames.scanlines, camera=frames.camera)


def _fit_on_paper_train(task: tuple[str, int, int]) -> Recogniser:
    """One learning method fitted on one seed's paper-train (a worker process's task)."""
    method, seed, camera_seed = task
    return fit_recogniser(method, paper_train(seed, camera_seed=camera_seed))


def _paper_train_fits(
    config: BenchmarkConfig, learners: Sequence[str], on_done: Callable[[], None]
) -> dict[tuple[str, int], Recogniser]:
    """Each of ``learners`` fitted on every seed's paper-train, in ``config.workers``
    processes; the methods that learn nothing are left to the caller."""
    tasks = [(method, seed, config.camera_seed) for seed in config.seeds for method in learners]
    if config.workers == 1 or len(tasks) < 2:
        fitted = []
        for task in tasks:
            fitted.append(_fit_on_paper_train(task))
            on_done()
    else:
        with ProcessPoolExecutor(max_workers=min(config.workers, len(tasks))) as pool:
            fitted = []
            for recogniser in pool.map(_fit_on_paper_train, tasks):
                fitted.append(recogniser)
                on_done()
    return {(method, seed): r for (method, seed, _), r in zip(tasks, fitted, strict=True)}


def fit_recogniser(method: str, train: FrameSet) -> Recogniser:
    """A recogniser by name, fitted on ``train`` (those that learn nothing just validate it)
    with its camera."""
    if train.labels is None:
        raise InputError("the training frames carry no labels")
    return make_recogniser(method).fit(train.scanlines, train.labels, camera=train.camera)


#: Scene groups of the large-test breakdown, in the order reports list them.
GROUPS = (
    "near",
    "middle",
    "far",
    "border",
    "goal-mouth",
    "no-ball",
    "wall-only",
    "corner",
    "turning",
    "stationary",
)


def sees_cut_corner(frames: FrameSet, world: WorldSpec = DEFAULT_WORLD) -> np.ndarray:
    """Whether some pixel of each frame sees one of the field's 45° corner walls, shape (N,).

    Traced again from ``robot_pose`` and ``ball_xy`` (at mid-exposure, as the labels are).
    """
    pose = frames.robot_pose
    seen = trace(pose, frames.ball_xy, frames.opponent_pose, world=world)
    angle = pose[:, 2:3] + pixel_angles(world.camera)
    cam = camera_position(pose, world)
    hit_x = cam[:, :1] + seen.distance * np.cos(angle)
    hit_y = cam[:, 1:] + seen.distance * np.sin(angle)
    on_corner = np.abs(hit_x) + np.abs(hit_y) >= world.field.diagonal_offset - 1e-9
    return (on_corner & (seen.labels == Label.WALL)).any(axis=1)


def breakdown(frames: FrameSet) -> dict[str, np.ndarray]:
    """Boolean masks of the scene groups of a generated test set.

    ``near``/``middle``/``far``: the ball truly seen at that distance class; ``border``,
    ``goal-mouth``, ``no-ball``: the scene kinds of ``meta["categories"]``; ``wall-only``: only
    walls in view (no robot either); ``corner``: only walls in view, a 45° corner wall among
    them; ``turning`` / ``stationary``: by ``turn_rate``. Groups whose truth the frames lack
    are left out.
    """
    groups: dict[str, np.ndarray] = {}
    if frames.ball_distance is not None:
        cls = distance_class(frames.ball_distance)
        for name, code in (
            ("near", DistanceClass.NEAR),
            ("middle", DistanceClass.MIDDLE),
            ("far", DistanceClass.FAR),
        ):
            groups[name] = cls == code
    if frames.labels is not None:
        wall_only = ~np.isin(frames.labels, (Label.BALL, Label.GOAL, Label.ROBOT)).any(axis=1)
        groups["wall-only"] = wall_only
        if frames.robot_pose is not None and frames.ball_xy is not None:
            groups["corner"] = wall_only & sees_cut_corner(frames)
    categories = frames.meta.get("categories")
    if isinstance(categories, list) and len(categories) == len(frames):
        kinds = np.asarray(categories)
        for name in ("border", "goal-mouth", "no-ball"):
            groups[name] = kinds == name
    if frames.turn_rate is not None:
        groups["turning"] = frames.turn_rate != 0
        groups["stationary"] = frames.turn_rate == 0
    return {g: groups[g] for g in GROUPS if g in groups}


@dataclass
class BenchmarkResult:
    """Everything :func:`run_benchmark` measured.

    Attributes
    ----------
    config : BenchmarkConfig
    records : list of Record
        Per seed and method on ``paper-test``, the means over seeds, ``large-test`` and its
        breakdown by scene group, and the paper's own Table 2.
    fitted : dict of str to Recogniser
        The recognisers fitted on ``paper-train`` of the first seed (as used on large-test).
    example : FrameSet
        The first seed's ``paper-test``, for plots.
    """

    config: BenchmarkConfig
    records: list[Record] = field(default_factory=list)
    fitted: dict[str, Recogniser] = field(default_factory=dict)
    example: FrameSet | None = None

    def find(
        self, method: str, metric: str, dataset: str, seed: int | None = None
    ) -> Record | None:
        """The record of one figure, or None."""
        for r in self.records:
            if (r.method, r.metric, r.dataset, r.seed) == (method, metric, dataset, seed):
                return r
        return None


def _means(records: Sequence[Record], methods: Sequence[str]) -> list[Record]:
    out = []
    per_seed = [r for r in records if r.dataset == "paper-test" and r.seed is not None]
    for method in methods:
        mine = [r for r in per_seed if r.method == method]
        for metric in dict.fromkeys(r.metric for r in mine):
            stats = mean_sd([r.value for r in mine if r.metric == metric])
            sd = stats.sd
            low = stats.mean - sd if np.isfinite(sd) else None
            high = stats.mean + sd if np.isfinite(sd) else None
            out.append(
                Record(method, metric, "paper-test", None, stats.mean, low, high, sd, stats.n)
            )
    return out


#: The method name of the distance estimator's records on the true extents.
TRUE_EXTENTS = "true-extents"

#: The figures of the distance estimator alone (on the true extents of a set).
DISTANCE_METRICS = ("ball_distance_error", "ball_distance_given", "distance_class")


def _true_extent_records(frames: FrameSet, seed: int) -> list[Record]:
    """The distance estimator's figures when it reads the true ball extents."""
    percept = attach_ball_distance(Percept.from_labels(frames.labels))
    metrics = [m for m in summarise(score_set(frames, percept)) if m.name in DISTANCE_METRICS]
    return _records(metrics, TRUE_EXTENTS, "large-test", seed)


#: Figures of opponent-test whose loss against large-test (the same scenes) is recorded.
OPPONENT_LOSS_METRICS = ("ball_presence", "ball_location")


def _opponent_records(
    method: str, large: FrameScores, frames: FrameSet, recogniser: Recogniser, seed: int
) -> list[Record]:
    scores = score_set(frames, predict_set(recogniser, frames))
    records = _records(summarise(scores) + failure_modes(scores), method, "opponent-test", seed)
    with_robot = scores.robot_truth
    records += _records(summarise(scores.subset(with_robot)), method, "opponent-test:robot", seed)
    for metric in OPPONENT_LOSS_METRICS:
        ok = f"{metric}_ok"
        loss, low, high = paired_loss(getattr(large, ok), getattr(scores, ok))
        records.append(
            Record(method, f"{metric}_loss", "opponent-test", seed, loss, low, high, n=len(scores))
        )
    return records


def camera_dataset(name: str) -> str:
    """The ``dataset`` of the records of another line camera's large-test."""
    return f"camera:{name}"


def _camera_records(config: BenchmarkConfig, bar: Progress, task: int | None) -> list[Record]:
    """Each other camera: its paper-train fits scored on its large-test."""
    records = []
    for name in config.cameras:
        world = world_with_camera(name)
        train = paper_train(config.seeds[0], camera_seed=config.camera_seed, world=world)
        test = large_test(
            config.large_seed, n=config.camera_frames, camera_seed=config.camera_seed, world=world
        )
        for method in config.camera_methods:
            bar.describe(task, f"camera {name}: {method}")
            recogniser = fit_recogniser(method, train)
            scores = score_set(test, recogniser.predict(test.scanlines, camera=test.camera))
            records += _records(summarise(scores), method, camera_dataset(name), config.large_seed)
            bar.advance(task)
    return records


def run_benchmark(config: BenchmarkConfig | None = None, quiet: bool = False) -> BenchmarkResult:
    """Run the paper's protocol for every seed and method, and large-test.

    Parameters
    ----------
    config : BenchmarkConfig, optional
        Seeds, methods and sizes; the defaults are the ``linescan benchmark`` defaults.
    quiet : bool
        No progress bar (it is shown only in a terminal anyway).

    Returns
    -------
    BenchmarkResult
    """
    config = config or BenchmarkConfig()
    result = BenchmarkResult(config)
    methods = config.methods
    with Progress(quiet=quiet) as bar:
        steps = len(config.seeds) * len(methods) + (len(methods) if config.large_n else 0)
        if config.camera_frames:
            steps += len(config.cameras) * len(config.camera_methods)
        learners = [method for method in methods if make_recogniser(method).learns]
        fitting = bar.add_task("fitting on paper-train", len(config.seeds) * len(learners))
        task = bar.add_task("benchmark", steps)
        fits = _paper_train_fits(config, learners, lambda: bar.advance(fitting))
        for seed in config.seeds:
            train = paper_train(seed, camera_seed=config.camera_seed)
            test = paper_test(seed, camera_seed=config.camera_seed)
            if result.example is None:
                result.example = test
            for method in methods:
                bar.describe(task, f"paper-test seed {seed}: {method}")
                recogniser = fits.get((method, seed)) or fit_recogniser(method, train)
                if method not in result.fitted:
                    result.fitted[method] = recogniser
                scores = score_set(test, predict_set(recogniser, test))
                result.records += _records(summarise(scores), method, "paper-test", seed)
                bar.advance(task)
        result.records += _means(result.records, methods)
        if config.large_n:
            large = large_test(config.large_seed, n=config.large_n, camera_seed=config.camera_seed)
            result.records += _true_extent_records(large, config.large_seed)
            groups = breakdown(large)
            opponents = None
            if config.opponents:
                opponents = opponent_test(
                    config.large_seed, n=config.large_n, camera_seed=config.camera_seed
                )
            for method in methods:
                bar.describe(task, f"large-test: {method}")
                scores = score_set(large, predict_set(result.fitted[method], large))
                seed = config.large_seed
                metrics = summarise(scores) + failure_modes(scores)
                result.records += _records(metrics, method, "large-test", seed)
                for group, mask in groups.items():
                    part = scores.subset(mask)
                    metrics = summarise(part) + failure_modes(part)
                    result.records += _records(metrics, method, f"large-test:{group}", seed)
                if opponents is not None:
                    bar.describe(task, f"opponent-test: {method}")
                    result.records += _opponent_records(
                        method, scores, opponents, result.fitted[method], seed
                    )
                bar.advance(task)
        if config.camera_frames:
            result.records += _camera_records(config, bar, task)
    for metric, row in PAPER_TABLE2.items():
        for method, value in row.items():
            result.records.append(Record(method, metric, "paper", None, float(value), None, None))
    return result
