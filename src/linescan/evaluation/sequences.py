"""Scoring on sequences: single-frame recognisers and their tracked versions, side by side.

The frames of an ``episodes`` set are judged with the benchmark's own metrics
(:func:`~linescan.evaluation.benchmark.score_set` → :meth:`FrameScores.subset` →
:func:`~linescan.evaluation.metrics.summarise`), over all frames and over the splits of
:data:`SPLITS`:

* ``stationary`` / ``turning`` — the robot's rate of turn during the exposure below / at least
  ``turning_rate``;
* ``entering-leaving`` — frames within ``transition_frames`` of the ball coming into or going
  out of view (in the same episode);
* ``occluded`` — an opponent is in view and the ball lies inside the field of view but is
  hidden by it, wholly or in part (its visible extent touches the opponent's pixels, or none of
  it shows);
* ``no-ball`` — frames without the ball in view, where a reported ball is a false ball.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.data.frames import FrameSet
from linescan.errors import InputError
from linescan.evaluation.benchmark import Record, fit_recogniser, score_set
from linescan.evaluation.metrics import Metric, summarise
from linescan.labels import Label
from linescan.modeling.tracking import TrackedSequence, TrackingRecogniser
from linescan.perception.registry import resolve_method
from linescan.play.episodes import episodes, sequence_starts
from linescan.progress import Progress
from linescan.representations.percept import Percept
from linescan.representations.robot import RobotDescription
from linescan.world import DEFAULT_WORLD, WorldSpec, camera_position

__all__ = [
    "SEQUENCE_SPLITS",
    "SPLITS",
    "SequenceBenchmarkConfig",
    "SequenceBenchmarkResult",
    "SequenceSplitSpec",
    "error_breakdown",
    "print_sequence_benchmark",
    "run_sequence_benchmark",
    "score_sequence",
    "sequence_splits",
    "sequence_table",
]

#: The splits of a sequence set, in the order reports list them.
SPLITS = ("all", "stationary", "turning", "entering-leaving", "occluded", "no-ball")

#: The metrics the side-by-side table shows, and the split each is read on.
TABLE_ROWS = (
    ("ball_location", "all"),
    ("ball_location", "stationary"),
    ("ball_location", "turning"),
    ("ball_location", "entering-leaving"),
    ("ball_location", "occluded"),
    ("ball_presence", "all"),
    ("false_ball", "no-ball"),
)


@dataclass(frozen=True)
class SequenceSplitSpec:
    """Where the splits of :data:`SPLITS` are drawn.

    Attributes
    ----------
    turning_rate : float
        Turn rate (rad/s) from which a frame is a turning one.
    transition_frames : int
        Frames either side of the ball entering or leaving the view that count as such.
    """

    turning_rate: float = 0.5
    transition_frames: int = 1


#: The default splits.
SEQUENCE_SPLITS = SequenceSplitSpec()


def sequence_splits(
    frames: FrameSet,
    spec: SequenceSplitSpec = SEQUENCE_SPLITS,
    world: WorldSpec = DEFAULT_WORLD,
) -> dict[str, np.ndarray]:
    """The frames of each split of :data:`SPLITS`.

    Parameters
    ----------
    frames : FrameSet
        A sequence with labels, ``turn_rate``, ``robot_pose``, ``ball_xy`` and ``episode``.

    Returns
    -------
    dict of str to numpy.ndarray of bool, shape (N,)
    """
    needed = ("labels", "turn_rate", "robot_pose", "ball_xy", "episode")
    missing = [name for name in needed if getattr(frames, name) is None]
    if missing:
        raise InputError(f"the frames carry no {', '.join(missing)}: the splits need them")
    starts = sequence_starts(frames)
    in_view = (frames.labels == Label.BALL).any(axis=1)
    change = np.zeros(len(frames), dtype=bool)
    change[1:] = (in_view[1:] != in_view[:-1]) & ~starts[1:]
    # A change at frame i marks frames i-1 and i; widen by transition_frames within episodes.
    near_change = change.copy()
    near_change[:-1] |= change[1:]
    for _ in range(spec.transition_frames - 1):
        grown = near_change.copy()
        grown[1:] |= near_change[:-1] & ~starts[1:]
        grown[:-1] |= near_change[1:] & ~starts[1:]
        near_change = grown
    camera = camera_position(frames.robot_pose, world)
    offset = frames.ball_xy - camera
    bearing = np.arctan2(offset[:, 1], offset[:, 0]) - frames.robot_pose[:, 2]
    bearing = (bearing + np.pi) % (2.0 * np.pi) - np.pi
    with np.errstate(invalid="ignore"):
        radius = 0.5 * world.ball.diameter
        half_width = np.arcsin(np.clip(radius / np.hypot(*offset.T), 0.0, 1.0))
        in_fov = np.abs(bearing) < 0.5 * world.camera.fov + half_width
    robot = frames.labels == Label.ROBOT
    ball = frames.labels == Label.BALL
    beside = np.zeros_like(ball)
    beside[:, 1:] |= ball[:, :-1] & robot[:, 1:]
    beside[:, :-1] |= ball[:, 1:] & robot[:, :-1]
    occluded = robot.any(axis=1) & in_fov & (beside.any(axis=1) | ~in_view)
    turning = np.abs(frames.turn_rate) >= spec.turning_rate
    return {
        "all": np.ones(len(frames), dtype=bool),
        "stationary": ~turning,
        "turning": turning,
        "entering-leaving": near_change,
        "occluded": occluded,
        "no-ball": ~in_view,
    }


def error_breakdown(
    frames: FrameSet,
    single: Percept,
    tracked: TrackedSequence,
    splits: dict[str, np.ndarray],
    fast_turn_rate: float = 2.0,
) -> dict[tuple[str, str, str, str, str], int]:
    """Where a tracked recogniser's wrong ball locations lie: frames counted by five causes.

    Parameters
    ----------
    frames : FrameSet
        The sequence, with labels and ``turn_rate``.
    single : Percept
        The inner recogniser's own answer for the frames.
    tracked : TrackedSequence
        The tracking recogniser's answer (percept and track per frame).
    splits : dict of str to numpy.ndarray of bool, shape (N,)
        :func:`sequence_splits` of the frames.
    fast_turn_rate : float
        Turn rate (rad/s, true) from which a frame counts as a fast turn (the tracking
        recogniser's ``steady_turn_rate``).

    Returns
    -------
    dict
        Frames by ``(error, inner, track before, turn, split)``, most frames first: *error*
        ``miss`` (a true ball not reported), ``false`` (a ball reported where there is none) or
        ``misplaced`` (reported outside the true extent ± 1); *inner* what the single frame
        said: ``none`` (no ball), ``right`` (the location right) or ``wrong``; *track before*
        the :class:`~linescan.modeling.ball_track.TrackStatus` name after the previous frame
        (``none`` at an episode's first); *turn* ``fast`` or ``slow``; *split*
        ``entering-leaving``, else ``occluded``, else ``-``.
    """
    if frames.turn_rate is None:
        raise InputError("the frames carry no turn_rate: the breakdown needs it")
    right_single = score_set(frames, single).ball_location_ok
    right_tracked = score_set(frames, tracked.percept).ball_location_ok
    truth = (frames.labels == Label.BALL).any(axis=1)
    seen = np.asarray(tracked.percept.ball_seen, dtype=bool)
    before = np.r_[0, tracked.track_status[:-1]]
    before[sequence_starts(frames)] = 0
    error = np.where(truth & ~seen, "miss", np.where(~truth & seen, "false", "misplaced"))
    inner = np.where(~single.ball_seen, "none", np.where(right_single, "right", "wrong"))
    status = np.array(["none", "tentative", "confirmed"])[before]
    turn = np.where(np.abs(frames.turn_rate) > fast_turn_rate, "fast", "slow")
    occluded = np.where(splits["occluded"], "occluded", "-")
    split = np.where(splits["entering-leaving"], "entering-leaving", occluded)
    wrong = ~right_tracked
    keys, counts = np.unique(
        np.column_stack([error, inner, status, turn, split])[wrong], axis=0, return_counts=True
    )
    order = np.lexsort((np.arange(counts.size), -counts))
    return {tuple(str(v) for v in keys[k]): int(counts[k]) for k in order}


def score_sequence(
    frames: FrameSet,
    percept: Percept,
    splits: dict[str, np.ndarray],
) -> dict[str, list[Metric]]:
    """The benchmark's metrics on each split, plus ``false_ball`` on the no-ball split.

    Returns
    -------
    dict of str to list of Metric
        By split name.
    """
    scores = score_set(frames, percept)
    out: dict[str, list[Metric]] = {}
    for name, mask in splits.items():
        metrics = summarise(scores.subset(mask))
        if name == "no-ball":
            presence = next(m for m in metrics if m.name == "ball_presence")
            # On frames without the ball, a wrong presence is a false ball.
            metrics.append(
                Metric(
                    "false_ball",
                    100.0 - presence.value,
                    presence.n - presence.k,
                    presence.n,
                    100.0 - presence.high,
                    100.0 - presence.low,
                )
            )
        out[name] = metrics
    return out


@dataclass(frozen=True)
class SequenceBenchmarkConfig:
    """What :func:`run_sequence_benchmark` runs.

    Attributes
    ----------
    methods : tuple of str
        Single-frame recognisers (``best`` resolves through the registry); each is scored alone
        and tracked.
    train_seed, train_frames : int
        The ``episodes`` set the learning recognisers are fitted on (a seed apart from the test;
        −1 for recognisers fitted elsewhere, as ``linescan evaluate --track`` reports them).
    test_seeds : tuple of int
        Seeds of the ``episodes`` sets scored.
    test_frames : int
        Frames of each test set.
    camera_seed : int
        The camera of every set.
    splits : SequenceSplitSpec
        Where the splits are drawn.
    """

    methods: tuple[str, ...] = ("pixelnet-motion", "pixelnet-sim", "neuro-fuzzy", "fuzzy-v2")
    train_seed: int = 100
    train_frames: int = 4000
    test_seeds: tuple[int, ...] = (1000,)
    test_frames: int = 4000
    camera_seed: int = 0
    splits: SequenceSplitSpec = SEQUENCE_SPLITS

    def __post_init__(self) -> None:
        # "best" and any other alias name the method it stands for.
        object.__setattr__(self, "methods", tuple(resolve_method(m) for m in self.methods))
        if not self.methods:
            raise InputError("the sequence benchmark needs at least one method")
        if not self.test_seeds:
            raise InputError("the sequence benchmark needs at least one test seed")
        if self.train_seed >= 0 and self.train_seed in self.test_seeds:
            raise InputError(f"the train seed {self.train_seed} is also a test seed")


@dataclass(frozen=True)
class SequenceBenchmarkResult:
    """Every figure of a sequence benchmark.

    Attributes
    ----------
    config : SequenceBenchmarkConfig
    methods : tuple of str
        Column names: each method, then ``METHOD+track``.
    records : list of Record
        ``dataset`` is ``"episodes:SPLIT"``, ``seed`` the test set's.
    """

    config: SequenceBenchmarkConfig
    methods: tuple[str, ...]
    records: list[Record]

    def find(self, method: str, metric: str, split: str, seed: int) -> Record | None:
        """The record of one cell, or None."""
        dataset = f"episodes:{split}"
        for record in self.records:
            if (record.method, record.metric, record.dataset, record.seed) == (
                method,
                metric,
                dataset,
                seed,
            ):
                return record
        return None


def run_sequence_benchmark(
    config: SequenceBenchmarkConfig | None = None,
    description: RobotDescription | None = None,
    quiet: bool = False,
) -> SequenceBenchmarkResult:
    """Fit each method on a training ``episodes`` set; score it alone and tracked on the tests.

    Parameters
    ----------
    config : SequenceBenchmarkConfig, optional
    description : RobotDescription, optional
        The robot the tracker assumes; default the simulated Khepera's nominal numbers.
    quiet : bool
        No progress bar.
    """
    config = config or SequenceBenchmarkConfig()
    if description is None:
        # Evaluation may know the simulator: the nominal numbers a controller would get.
        from linescan.platform.simulated import robot_description

        description = robot_description()
    columns: list[str] = []
    records: list[Record] = []
    with Progress(quiet) as progress:
        task = progress.add_task(
            "sequence benchmark", 1 + len(config.test_seeds) * (1 + len(config.methods))
        )
        train = episodes(config.train_seed, n=config.train_frames, camera_seed=config.camera_seed)
        fitted = {m: fit_recogniser(m, train) for m in config.methods}
        progress.advance(task)
        for seed in config.test_seeds:
            test = episodes(seed, n=config.test_frames, camera_seed=config.camera_seed)
            splits = sequence_splits(test, config.splits)
            progress.advance(task)
            for method, recogniser in fitted.items():
                tracked = TrackingRecogniser(recogniser, description)
                for name, percept in (
                    (
                        method,
                        tracked.predict_frames(
                            test.scanlines, test.encoders, test.time, test.episode
                        ),
                    ),
                    (
                        tracked.name,
                        tracked.predict_sequence(
                            test.scanlines, test.encoders, test.time, test.episode
                        ),
                    ),
                ):
                    if name not in columns:
                        columns.append(name)
                    for split, metrics in score_sequence(test, percept, splits).items():
                        records += [
                            Record(
                                name,
                                m.name,
                                f"episodes:{split}",
                                seed,
                                m.value,
                                m.low,
                                m.high,
                                n=m.n,
                            )
                            for m in metrics
                        ]
                progress.advance(task)
    return SequenceBenchmarkResult(config, tuple(columns), records)


def sequence_table(result: SequenceBenchmarkResult, seed: int) -> list[list[str]]:
    """The side-by-side table of one test seed: a header row, then one row per metric/split."""
    header = ["", *result.methods]
    rows = [header]
    for metric, split in TABLE_ROWS:
        some = result.find(result.methods[0], metric, split, seed)
        frames = "" if some is None else f", {some.n} frames"
        row = [f"{metric.replace('_', ' ')} ({split}{frames})"]
        for method in result.methods:
            record = result.find(method, metric, split, seed)
            if record is None or record.n == 0 or np.isnan(record.value):
                row.append("–")
            else:
                row.append(f"{record.value:.1f} [{record.low:.1f}–{record.high:.1f}]")
        rows.append(row)
    return rows


def print_sequence_benchmark(
    result: SequenceBenchmarkResult, stream=None, title: str | None = None
) -> None:
    """Print the side-by-side table of each test seed (percent, 95 % Wilson interval)."""
    from rich.console import Console
    from rich.table import Table

    console = Console(file=stream, highlight=False, width=200)
    for seed in result.config.test_seeds:
        rows = sequence_table(result, seed)
        heading = title or (
            f"episodes seed {seed} ({result.config.test_frames} frames), fitted on "
            f"episodes seed {result.config.train_seed}"
        )
        table = Table(title=f"{heading}: percent [95 % Wilson interval]")
        for i, name in enumerate(rows[0]):
            table.add_column(name, justify="left" if i == 0 else "right")
        for row in rows[1:]:
            table.add_row(*row)
        console.print(table)
