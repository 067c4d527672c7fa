"""The benchmark's metrics (the paper's section V made exact; ``docs/metrics.md``).

Two steps, so that a set can be scored once and summarised over any subset of its frames:

1. :func:`score_frames` judges every frame: presence and location of the ball and the goal,
   the distance class, and a per-frame pixel confusion matrix (arrays over frames, no loop).
2. :func:`summarise` turns those judgements into :class:`Metric` records, percentages with their
   95 % Wilson intervals, named by :data:`METRIC_NAMES`.

Definitions (exact):

- ball presence correct: predicted ``ball_seen`` equals truth (truth: at least one BALL pixel);
- ball location correct: presence correct and either the ball truly absent, or the predicted
  centre within the true extent widened by one pixel each side,
  ``first − 1 <= centre <= last + 1``; the true extent is ``first..last`` BALL pixel of the true
  labels (span), or the data's own ``ball_extent``;
- rate = frames with location correct / frames with presence correct;
- the goal likewise (truth: at least one GOAL pixel; predicted centre of ``goal_extent``);
- distance class accuracy over frames where the ball is truly seen, the true class is known and
  the method gives a class (not ``UNKNOWN``);
- ball distance error: the median of ``|estimated − true|`` camera-to-ball distance, in
  centimetres (not a percentage), over the frames with a whole ball (its true extent clear of
  the image border) truly nearer than the far class (0.40 m) that the method gives a distance
  for; its ``k`` counts those frames and its ``n`` all such whole balls, its interval is the
  distribution-free one of a median (order statistics,
  :func:`~linescan.evaluation.stats.median_interval_normal`);
- ball distance given: the share of those whole balls the method gives a distance for;
- robot presence correct: the method's robot seen (``robot_extent``) equals truth (at least one
  ROBOT pixel);
- pixel accuracy and, per class (WALL, BALL, GOAL, ROBOT), precision ``TP / (TP + FP)``, recall
  ``TP / (TP + FN)`` and F1 ``2 TP / (2 TP + FP + FN)``, over all pixels of all frames.

A ratio over zero cases is NaN (with ``n = 0``), never 0 or 1: a class absent from both truth and
prediction has NaN precision, recall and F1; a class present but never predicted has NaN
precision, recall 0 and F1 0. Metrics a method cannot be scored on (pixel metrics without
labels, goal metrics without ``goal_seen``, distance without ``distance_class`` or
``ball_distance``, robot presence without ``robot_extent``) are left out of the summary, not
reported as 0.

Intervals treat frames (or pixels) as independent trials; for pixel metrics, whose pixels are
correlated within a frame, they are too narrow and are best read beside the spread over seeds.
F1 is not a proportion of trials; its interval is that of the Jaccard index
``J = TP / (TP + FP + FN)`` (a proportion of the pixels in truth or prediction) mapped through
``F1 = 2 J / (1 + J)``, which is monotone.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from linescan.errors import InputError
from linescan.evaluation.stats import CONFIDENCE, median_interval_normal, wilson_interval
from linescan.labels import POSITION_WORDS, DistanceClass, Label, label_runs_extent
from linescan.representations.percept import Percept
from linescan.validation import as_array, as_labels

__all__ = [
    "CLASS_NAMES",
    "FAILURE_METRIC_NAMES",
    "LOCATION_TOLERANCE",
    "METRIC_NAMES",
    "FrameScores",
    "Metric",
    "ScoreTotals",
    "evaluate",
    "failure_modes",
    "score_frames",
    "summarise",
]

#: Lower-case class names used in metric names, in label-code order.
CLASS_NAMES: tuple[str, ...] = tuple(label.name.lower() for label in Label)

#: Every metric name the benchmark writes, in the order :func:`summarise` returns them.
METRIC_NAMES: tuple[str, ...] = (
    "ball_presence",
    "ball_location",
    "rate",
    "goal_presence",
    "goal_location",
    "distance_class",
    "ball_distance_error",
    "ball_distance_given",
    "robot_presence",
    "pixel_accuracy",
    "precision_wall",
    "recall_wall",
    "f1_wall",
    "precision_ball",
    "recall_ball",
    "f1_ball",
    "precision_goal",
    "recall_goal",
    "f1_goal",
    "precision_robot",
    "recall_robot",
    "f1_robot",
)

#: How a method fails, in the order :func:`failure_modes` returns them: frames with the ball in
#: view where it says "no ball"; frames without the ball where it reports one; true ball pixels
#: it labels WALL, and GOAL.
FAILURE_METRIC_NAMES: tuple[str, ...] = (
    "ball_missed",
    "ball_false",
    "ball_as_wall",
    "ball_as_goal",
)

#: Pixels by which the true extent is widened on each side when judging a location.
LOCATION_TOLERANCE = 1

_N_CLASSES = len(Label)


@dataclass(frozen=True)
class Metric:
    """One figure of the benchmark.

    Attributes
    ----------
    name : str
        One of :data:`METRIC_NAMES`.
    value : float
        ``100 · k / n`` in percent; NaN when ``n == 0``.
    k, n : int
        Numerator and denominator (for F1, ``2 TP`` and ``2 TP + FP + FN``).
    low, high : float
        95 % Wilson interval in percent (for F1, see the module notes); NaN when ``n == 0``.
    """

    name: str
    value: float
    k: int
    n: int
    low: float
    high: float


@dataclass(frozen=True, eq=False)
class FrameScores:
    """Per-frame judgements of one method on a set of N frames.

    Attributes
    ----------
    ball_truth : numpy.ndarray of bool, shape (N,)
        Whether the ball is truly in view.
    ball_presence_ok, ball_location_ok : numpy.ndarray of bool, shape (N,)
        Ball presence and location correct.
    goal_truth : numpy.ndarray of bool, shape (N,)
        Whether the goal is truly in view.
    goal_presence_ok, goal_location_ok : numpy.ndarray of bool, shape (N,), or None
        Goal presence and location correct; None when the method does not say where the goal is
        (location also None when it gives ``goal_seen`` but no ``goal_extent``).
    distance_ok : numpy.ndarray of float64, shape (N,), or None
        1.0 / 0.0 where the distance class is judged and right / wrong, NaN where it is not
        judged; None when the method gives no class or the truth has none.
    distance_error : numpy.ndarray of float64, shape (N,), or None
        ``|estimated − true|`` ball distance in metres for a whole ball truly nearer than the
        far class: NaN where the method gives no distance for it, and NaN too where the frame is
        not judged (see ``distance_judged``); None when the method or the truth has no distance.
    distance_judged : numpy.ndarray of bool, shape (N,), or None
        The frames ``distance_error`` is over (whole balls nearer than the far class).
    robot_truth : numpy.ndarray of bool, shape (N,)
        Whether an opponent robot is truly in view (some pixel labelled ROBOT).
    robot_presence_ok : numpy.ndarray of bool, shape (N,), or None
        Robot presence correct; None when the method does not say (no ``robot_extent``).
    confusion : numpy.ndarray of int64, shape (N, 4, 4), or None
        Pixel counts per frame, ``confusion[i, true, predicted]``; None without predicted labels.
    """

    ball_truth: np.ndarray
    ball_presence_ok: np.ndarray
    ball_location_ok: np.ndarray
    goal_truth: np.ndarray
    goal_presence_ok: np.ndarray | None = None
    goal_location_ok: np.ndarray | None = None
    distance_ok: np.ndarray | None = None
    confusion: np.ndarray | None = None
    distance_error: np.ndarray | None = None
    distance_judged: np.ndarray | None = None
    robot_truth: np.ndarray | None = None
    robot_presence_ok: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.ball_truth.shape[0])

    def subset(self, index: np.ndarray | slice) -> FrameScores:
        """The scores of some frames (a boolean mask, integer indices or a slice)."""
        return FrameScores(
            **{
                f.name: None if getattr(self, f.name) is None else getattr(self, f.name)[index]
                for f in fields(self)
            }
        )


def _extent_array(extent: object, n_frames: int, name: str) -> np.ndarray:
    arr = as_array(extent, name)
    if arr.shape != (n_frames, 2) or not np.issubdtype(arr.dtype, np.integer):
        raise InputError(
            f"{name} must be integers of shape ({n_frames}, 2); got {arr.dtype} {arr.shape}"
        )
    return arr.astype(np.int64)


def _frame_array(value: object, n_frames: int, name: str, dtype: type) -> np.ndarray:
    arr = as_array(value, name)
    if arr.shape != (n_frames,):
        raise InputError(f"{name} must have shape ({n_frames},); got {arr.shape}")
    return arr.astype(dtype)


def _true_extent(true_labels: np.ndarray, label: Label, given: object, name: str) -> np.ndarray:
    from_labels = label_runs_extent(true_labels, label, mode="span")
    if given is None:
        return from_labels
    extent = _extent_array(given, true_labels.shape[0], name)
    disagree = (extent[:, 0] >= 0) != (from_labels[:, 0] >= 0)
    if np.any(disagree):
        frame = int(np.argmax(disagree))
        raise InputError(
            f"{name} and the true labels disagree on whether the {label.name.lower()} is seen"
            f" (first in frame {frame})"
        )
    return extent


def _location_ok(
    presence_ok: np.ndarray, truth: np.ndarray, centre: np.ndarray, extent: np.ndarray
) -> np.ndarray:
    # NaN centres compare False, so "seen but no centre" is a wrong location.
    inside = (centre >= extent[:, 0] - LOCATION_TOLERANCE) & (
        centre <= extent[:, 1] + LOCATION_TOLERANCE
    )
    return presence_ok & (~truth | inside)


def _centre_of(extent: np.ndarray) -> np.ndarray:
    return np.where(extent[:, 0] >= 0, extent.sum(axis=1) / 2.0, np.nan)


def score_frames(
    true_labels: object,
    percept: Percept,
    *,
    true_ball_extent: object = None,
    true_goal_extent: object = None,
    true_distance_class: object = None,
    true_ball_distance: object = None,
) -> FrameScores:
    """Judge a method's percept frame by frame.

    Parameters
    ----------
    true_labels : array_like of int, shape (N, n_pixels)
        True per-pixel label codes, of the percept's camera (``percept.camera``).
    percept : Percept
        The method's answer for the same N frames.
    true_ball_extent, true_goal_extent : array_like of int, shape (N, 2), optional
        The data's own extents (``-1, -1`` when unseen); by default the span of BALL (GOAL)
        pixels of ``true_labels``. They must agree with the labels on whether the object is seen.
    true_distance_class : array_like of int, shape (N,), optional
        True :class:`~linescan.labels.DistanceClass` codes (``UNKNOWN`` where the ball is not
        seen), e.g. ``distance_class(ball_distance)``; needed for the distance class metric.
    true_ball_distance : array_like of float, shape (N,), optional
        True camera-to-ball-centre distance in metres (NaN where the ball is not seen); needed
        for the distance error.

    Returns
    -------
    FrameScores

    Raises
    ------
    InputError
        On labels or arrays of the wrong shape, or a percept of another length.
    """
    labels = as_labels(true_labels, name="true_labels", camera=percept.camera)
    n_frames = labels.shape[0]
    if len(percept) != n_frames:
        raise InputError(f"the percept has {len(percept)} frame(s) but true_labels has {n_frames}")

    ball_extent = _true_extent(labels, Label.BALL, true_ball_extent, "true_ball_extent")
    ball_truth = ball_extent[:, 0] >= 0
    ball_seen = _frame_array(percept.ball_seen, n_frames, "percept.ball_seen", bool)
    ball_centre = _frame_array(percept.ball_centre, n_frames, "percept.ball_centre", float)
    ball_presence_ok = ball_seen == ball_truth
    ball_location_ok = _location_ok(ball_presence_ok, ball_truth, ball_centre, ball_extent)

    goal_extent = _true_extent(labels, Label.GOAL, true_goal_extent, "true_goal_extent")
    goal_truth = goal_extent[:, 0] >= 0
    goal_presence_ok = goal_location_ok = None
    if percept.goal_seen is not None:
        goal_seen = _frame_array(percept.goal_seen, n_frames, "percept.goal_seen", bool)
        goal_presence_ok = goal_seen == goal_truth
        if percept.goal_extent is not None:
            predicted = _extent_array(percept.goal_extent, n_frames, "percept.goal_extent")
            goal_centre = np.where(goal_seen, _centre_of(predicted), np.nan)
            goal_location_ok = _location_ok(goal_presence_ok, goal_truth, goal_centre, goal_extent)

    distance_ok = None
    if percept.distance_class is not None and true_distance_class is not None:
        predicted_class = _frame_array(
            percept.distance_class, n_frames, "percept.distance_class", np.int64
        )
        true_class = _frame_array(true_distance_class, n_frames, "true_distance_class", np.int64)
        judged = (
            ball_truth
            & (true_class != DistanceClass.UNKNOWN)
            & (predicted_class != DistanceClass.UNKNOWN)
        )
        distance_ok = np.where(judged, (predicted_class == true_class).astype(float), np.nan)

    distance_error = distance_judged = None
    if percept.ball_distance is not None and true_ball_distance is not None:
        estimate = _frame_array(percept.ball_distance, n_frames, "percept.ball_distance", float)
        true_distance = _frame_array(true_ball_distance, n_frames, "true_ball_distance", float)
        whole = (ball_extent[:, 0] > 0) & (ball_extent[:, 1] < labels.shape[1] - 1)
        with np.errstate(invalid="ignore"):
            distance_judged = ball_truth & whole & (true_distance < POSITION_WORDS.far_from)
        error = np.abs(estimate - true_distance)
        distance_error = np.where(distance_judged, error, np.nan)

    robot_truth = (labels == Label.ROBOT).any(axis=1)
    robot_presence_ok = None
    if percept.robot_extent is not None:
        robot_extent = _extent_array(percept.robot_extent, n_frames, "percept.robot_extent")
        robot_presence_ok = (robot_extent[:, 0] >= 0) == robot_truth

    confusion = None
    if percept.labels is not None:
        predicted_labels = as_labels(
            percept.labels, n_frames=n_frames, name="percept.labels", camera=percept.camera
        )
        frame = np.arange(n_frames)[:, np.newaxis]
        cell = (frame * _N_CLASSES + labels) * _N_CLASSES + predicted_labels
        counts = np.bincount(cell.ravel(), minlength=n_frames * _N_CLASSES * _N_CLASSES)
        confusion = counts.reshape(n_frames, _N_CLASSES, _N_CLASSES).astype(np.int64)

    return FrameScores(
        ball_truth=ball_truth,
        ball_presence_ok=ball_presence_ok,
        ball_location_ok=ball_location_ok,
        goal_truth=goal_truth,
        goal_presence_ok=goal_presence_ok,
        goal_location_ok=goal_location_ok,
        distance_ok=distance_ok,
        confusion=confusion,
        distance_error=distance_error,
        distance_judged=distance_judged,
        robot_truth=robot_truth,
        robot_presence_ok=robot_presence_ok,
    )


def _proportion(name: str, k: int, n: int, confidence: float) -> Metric:
    low, high = wilson_interval(k, n, confidence)
    value = 100.0 * k / n if n else float("nan")
    return Metric(name, value, int(k), int(n), 100.0 * float(low), 100.0 * float(high))


def _f1(name: str, tp: int, fp: int, fn: int, confidence: float) -> Metric:
    k, n = 2 * tp, 2 * tp + fp + fn
    jaccard_low, jaccard_high = wilson_interval(tp, tp + fp + fn, confidence)
    value = 100.0 * k / n if n else float("nan")
    low = 100.0 * float(2.0 * jaccard_low / (1.0 + jaccard_low))
    high = 100.0 * float(2.0 * jaccard_high / (1.0 + jaccard_high))
    return Metric(name, value, int(k), int(n), low, high)


#: Centimetres in a metre (distance errors are reported in cm).
_CM = 100.0


def _median_error(name: str, totals: ScoreTotals, confidence: float) -> Metric:
    given = totals.distance_errors
    if given.size == 0:
        return Metric(name, float("nan"), 0, totals.distance_cases, float("nan"), float("nan"))
    low, high = median_interval_normal(given, confidence)
    return Metric(
        name,
        _CM * float(np.median(given)),
        int(given.size),
        totals.distance_cases,
        _CM * low,
        _CM * high,
    )


def _sum(values: np.ndarray | None) -> int | None:
    return None if values is None else int(values.sum())


@dataclass(frozen=True, eq=False)
class ScoreTotals:
    """What :func:`summarise` needs of a set's :class:`FrameScores`: counts, the pixel
    confusion summed over frames and the distance errors, so that a set scored a block at a
    time (``ScoreTotals.of(block_scores)`` added up) is summarised exactly as in one piece.

    Attributes
    ----------
    frames, ball_presence, ball_location : int
        Frames, and frames with ball presence and location correct.
    goal_presence, goal_location, robot_presence : int or None
        Frames with these correct; None where the scores have none.
    distance_right, distance_judged : int or None
        Frames whose distance class is right, and judged.
    distance_errors : numpy.ndarray of float64 or None
        The distance errors given (metres), in frame order; ``distance_cases`` the frames
        judged.
    confusion : numpy.ndarray of int64, shape (4, 4), or None
        Pixel counts over all frames, ``confusion[true, predicted]``.
    """

    frames: int
    ball_presence: int
    ball_location: int
    goal_presence: int | None = None
    goal_location: int | None = None
    distance_right: int | None = None
    distance_judged: int | None = None
    distance_errors: np.ndarray | None = None
    distance_cases: int = 0
    robot_presence: int | None = None
    confusion: np.ndarray | None = None

    @classmethod
    def of(cls, scores: FrameScores) -> ScoreTotals:
        """The totals of per-frame judgements."""
        distance_right = distance_judged = None
        if scores.distance_ok is not None:
            judged = ~np.isnan(scores.distance_ok)
            distance_right = int(scores.distance_ok[judged].sum())
            distance_judged = int(judged.sum())
        errors, cases = None, 0
        if scores.distance_error is not None:
            error = scores.distance_error[scores.distance_judged]
            errors, cases = error[~np.isnan(error)], int(scores.distance_judged.sum())
        return cls(
            frames=len(scores),
            ball_presence=int(scores.ball_presence_ok.sum()),
            ball_location=int(scores.ball_location_ok.sum()),
            goal_presence=_sum(scores.goal_presence_ok),
            goal_location=_sum(scores.goal_location_ok),
            distance_right=distance_right,
            distance_judged=distance_judged,
            distance_errors=errors,
            distance_cases=cases,
            robot_presence=_sum(scores.robot_presence_ok),
            confusion=None if scores.confusion is None else scores.confusion.sum(axis=0),
        )

    def __add__(self, other: ScoreTotals) -> ScoreTotals:
        """The totals of two sets of frames, one after the other.

        Raises
        ------
        InputError
            When one holds a kind of score the other has not (scores of two methods).
        """
        parts: dict[str, object] = {}
        for name in (f.name for f in fields(self)):
            mine, theirs = getattr(self, name), getattr(other, name)
            if (mine is None) != (theirs is None):
                raise InputError(f"cannot add scores with {name} to scores without")
            if mine is None or name != "distance_errors":
                parts[name] = None if mine is None else mine + theirs  # counts, the confusion
            else:
                parts[name] = np.concatenate([mine, theirs])
        return ScoreTotals(**parts)


def summarise(scores: FrameScores | ScoreTotals, confidence: float = CONFIDENCE) -> list[Metric]:
    """Percentages with Wilson intervals from per-frame judgements.

    Parameters
    ----------
    scores : FrameScores or ScoreTotals
        From :func:`score_frames` (or a :meth:`FrameScores.subset` of it), or the totals of a
        set scored a block at a time (the same figures as its scores in one piece).
    confidence : float
        Confidence level of the intervals.

    Returns
    -------
    list of Metric
        In the order of :data:`METRIC_NAMES`, leaving out the metrics the method cannot be scored
        on (see the module notes).
    """
    totals = scores if isinstance(scores, ScoreTotals) else ScoreTotals.of(scores)
    presence, location, n_frames = totals.ball_presence, totals.ball_location, totals.frames
    metrics = [
        _proportion("ball_presence", presence, n_frames, confidence),
        _proportion("ball_location", location, n_frames, confidence),
        _proportion("rate", location, presence, confidence),
    ]
    for name in ("goal_presence", "goal_location"):
        if getattr(totals, name) is not None:
            metrics.append(_proportion(name, getattr(totals, name), n_frames, confidence))
    if totals.distance_right is not None:
        metrics.append(
            _proportion("distance_class", totals.distance_right, totals.distance_judged, confidence)
        )
    if totals.distance_errors is not None:
        error = _median_error("ball_distance_error", totals, confidence)
        metrics.append(error)
        metrics.append(_proportion("ball_distance_given", error.k, error.n, confidence))
    if totals.robot_presence is not None:
        metrics.append(_proportion("robot_presence", totals.robot_presence, n_frames, confidence))
    if totals.confusion is not None:
        total = totals.confusion  # (true, predicted)
        metrics.append(
            _proportion("pixel_accuracy", int(np.trace(total)), int(total.sum()), confidence)
        )
        true_positive = np.diag(total)
        predicted = total.sum(axis=0)
        actual = total.sum(axis=1)
        for code, class_name in enumerate(CLASS_NAMES):
            tp = int(true_positive[code])
            fp, fn = int(predicted[code]) - tp, int(actual[code]) - tp
            metrics.append(_proportion(f"precision_{class_name}", tp, tp + fp, confidence))
            metrics.append(_proportion(f"recall_{class_name}", tp, tp + fn, confidence))
            metrics.append(_f1(f"f1_{class_name}", tp, fp, fn, confidence))
    return metrics


def failure_modes(scores: FrameScores, confidence: float = CONFIDENCE) -> list[Metric]:
    """How a method fails: missed and false balls, and where the true ball pixels went.

    Parameters
    ----------
    scores : FrameScores
        From :func:`score_frames` (or a subset of it).
    confidence : float
        Confidence level of the intervals.

    Returns
    -------
    list of Metric
        ``ball_missed`` (over frames with the ball in view), ``ball_false`` (over frames without
        it) and, for methods that label pixels, ``ball_as_wall`` and ``ball_as_goal`` (over the
        true BALL pixels); in the order of :data:`FAILURE_METRIC_NAMES`.
    """
    truth, wrong = scores.ball_truth, ~scores.ball_presence_ok
    metrics = [
        _proportion("ball_missed", int((truth & wrong).sum()), int(truth.sum()), confidence),
        _proportion("ball_false", int((~truth & wrong).sum()), int((~truth).sum()), confidence),
    ]
    if scores.confusion is not None:
        ball_row = scores.confusion[:, Label.BALL, :].sum(axis=0)  # true BALL pixels, by label
        total = int(ball_row.sum())
        metrics.append(_proportion("ball_as_wall", int(ball_row[Label.WALL]), total, confidence))
        metrics.append(_proportion("ball_as_goal", int(ball_row[Label.GOAL]), total, confidence))
    return metrics


def evaluate(
    true_labels: object,
    percept: Percept,
    *,
    true_ball_extent: object = None,
    true_goal_extent: object = None,
    true_distance_class: object = None,
    true_ball_distance: object = None,
    confidence: float = CONFIDENCE,
) -> list[Metric]:
    """:func:`score_frames` then :func:`summarise`, for a whole set at once."""
    scores = score_frames(
        true_labels,
        percept,
        true_ball_extent=true_ball_extent,
        true_goal_extent=true_goal_extent,
        true_distance_class=true_distance_class,
        true_ball_distance=true_ball_distance,
    )
    return summarise(scores, confidence)
