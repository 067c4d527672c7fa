"""Robustness: every method fitted on the standard world, scored in changed worlds.

Each change of :data:`WORLD_CHANGES` is one row of a declarative table: a
:func:`dataclasses.replace` of the :class:`~linescan.world.WorldSpec`, of the test mix, or of the
camera's seed. Every changed set is drawn with the same seed as the standard one, and the scene
draws (robot poses, balls, turn rates) are geometry only, so that the sets hold the same scenes
frame by frame and differ only by what was changed (and the noise that shifts). The loss of a
method under a change is therefore a *paired* difference: the mean over frames of
``correct(standard) − correct(changed)``, with the normal-approximation interval of that mean.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from linescan.data.frames import FrameSet
from linescan.data.protocols import PAPER_TEST_MIX, PaperTestMix, large_test, paper_train
from linescan.errors import InputError
from linescan.evaluation.benchmark import Record, fit_recogniser, predict_set, score_set
from linescan.evaluation.metrics import FrameScores, summarise
from linescan.evaluation.stats import paired_loss
from linescan.perception.base import Recogniser
from linescan.perception.registry import RECOGNISERS
from linescan.progress import Progress
from linescan.validation import as_seed
from linescan.world import DEFAULT_WORLD, WorldSpec

__all__ = [
    "ROBUSTNESS_METRICS",
    "WORLD_CHANGES",
    "RobustnessConfig",
    "RobustnessResult",
    "WorldChange",
    "distinct_methods",
    "run_robustness",
]

#: The figures the study reports, per method and world.
ROBUSTNESS_METRICS = ("ball_presence", "ball_location", "pixel_accuracy")


@dataclass(frozen=True)
class WorldChange:
    """One changed world: what differs from the one the methods were fitted on.

    Attributes
    ----------
    name : str
        Short name, as in records (``dataset`` is ``"robustness:NAME"``).
    what : str
        One line saying what changed, with the numbers.
    world : WorldSpec
        The world the test frames are rendered in.
    mix : PaperTestMix
        The make-up of the test frames.
    camera_seed : int
        The camera the frames are taken with (fixed-pattern noise).
    """

    name: str
    what: str
    world: WorldSpec = DEFAULT_WORLD
    mix: PaperTestMix = PAPER_TEST_MIX
    camera_seed: int = 0


def _changed(**concerns: dict[str, float]) -> WorldSpec:
    """DEFAULT_WORLD with some fields of some concerns replaced, e.g. ``sensor={...}``."""
    return replace(
        DEFAULT_WORLD,
        **{
            concern: replace(getattr(DEFAULT_WORLD, concern), **values)
            for concern, values in concerns.items()
        },
    )


_W = DEFAULT_WORLD

#: The standard world and the changes of the study, in the order reports list them. The
#: changed reflectances are ±0.10 for the ball (0.75 → 0.85 / 0.65: a cleaner or a dirtier,
#: worn ball) and ×0.9 for the walls; the unseen camera is camera seed 1 (every set and fit
#: uses seed 0); the opponent stands ahead of the camera in every frame.
WORLD_CHANGES: tuple[WorldChange, ...] = (
    WorldChange("standard", "the world the methods were fitted on"),
    WorldChange(
        "read-noise-x2",
        f"read noise ×2 (σ {2 * _W.sensor.read_noise_std * 255:.0f}/255)",
        _changed(sensor={"read_noise_std": 2.0 * _W.sensor.read_noise_std}),
    ),
    WorldChange(
        "decay-x0.5",
        f"illumination decay length ×0.5 ({0.5 * _W.shading.illumination_decay:g} m)",
        _changed(shading={"illumination_decay": 0.5 * _W.shading.illumination_decay}),
    ),
    WorldChange(
        "decay-x2",
        f"illumination decay length ×2 ({2.0 * _W.shading.illumination_decay:g} m)",
        _changed(shading={"illumination_decay": 2.0 * _W.shading.illumination_decay}),
    ),
    WorldChange(
        "exposure-off",
        "exposure adaptation off (gain 1)",
        _changed(sensor={"gain_exponent": 0.0}),
    ),
    WorldChange(
        "ball-brighter",
        f"ball reflectance {_W.ball.reflectance:g} → {_W.ball.reflectance + 0.10:g}",
        _changed(ball={"reflectance": _W.ball.reflectance + 0.10}),
    ),
    WorldChange(
        "ball-darker",
        f"ball reflectance {_W.ball.reflectance:g} → {_W.ball.reflectance - 0.10:g}",
        _changed(ball={"reflectance": _W.ball.reflectance - 0.10}),
    ),
    WorldChange(
        "walls-darker",
        f"walls 10 % darker (reflectance {0.9 * _W.field.wall_reflectance:g})",
        _changed(field={"wall_reflectance": 0.9 * _W.field.wall_reflectance}),
    ),
    WorldChange("unseen-camera", "another camera's fixed-pattern noise (seed 1)", camera_seed=1),
    WorldChange(
        "opponent",
        "an opponent robot ahead of the camera in every frame",
        mix=replace(PAPER_TEST_MIX, opponents=1.0),
    ),
)


def distinct_methods(names: Sequence[str] | None = None) -> tuple[str, ...]:
    """Registered method names, each recogniser once (an alias of another name is dropped).

    Parameters
    ----------
    names : sequence of str, optional
        Names to keep, in their order; default every registered name.

    Raises
    ------
    InputError
        On an unknown name.
    """
    names = tuple(RECOGNISERS) if names is None else tuple(names)
    unknown = [n for n in names if n not in RECOGNISERS]
    if unknown:
        raise InputError(f"unknown method(s) {unknown}; known methods: {', '.join(RECOGNISERS)}")
    seen: list[tuple[str, str, dict]] = []
    out = []
    for name in dict.fromkeys(names):
        entry = RECOGNISERS[name]
        if entry in seen:
            continue
        seen.append(entry)
        out.append(name)
    return tuple(out)


@dataclass(frozen=True)
class RobustnessConfig:
    """What :func:`run_robustness` runs.

    Attributes
    ----------
    n_frames : int
        Frames of each world's test set (large-test's mix).
    seed : int
        Seed of every world's test set, apart from the benchmark's (large-test 1000) and the
        validation seeds used elsewhere (2000, 5000).
    train_seed : int
        Seed of the ``paper-train`` every method is fitted on, in the standard world.
    methods : tuple of str
        Recogniser names; each recogniser once (:func:`distinct_methods`).
    changes : tuple of WorldChange
        The worlds, the first being the standard one the losses are measured against.
    """

    n_frames: int = 2_000
    seed: int = 3_000
    train_seed: int = 0
    methods: tuple[str, ...] = field(default_factory=distinct_methods)
    changes: tuple[WorldChange, ...] = WORLD_CHANGES

    def __post_init__(self) -> None:
        if isinstance(self.n_frames, bool) or int(self.n_frames) != self.n_frames:
            raise InputError(f"n_frames must be an integer; got {self.n_frames!r}")
        if self.n_frames < 1:
            raise InputError(f"the robustness sets need at least 1 frame; got {self.n_frames}")
        as_seed(self.seed, "seed")
        as_seed(self.train_seed, "train_seed")
        if not self.methods:
            raise InputError("the robustness study needs at least one method")
        object.__setattr__(self, "methods", distinct_methods(self.methods))
        if len(self.changes) < 2:
            raise InputError("the robustness study needs the standard world and a change")
        names = [c.name for c in self.changes]
        if len(set(names)) != len(names):
            raise InputError(f"world change names must be distinct; got {names}")


@dataclass
class RobustnessResult:
    """Everything :func:`run_robustness` measured.

    Attributes
    ----------
    config : RobustnessConfig
    records : list of Record
        Per method and world: each metric of :data:`ROBUSTNESS_METRICS` on
        ``"robustness:WORLD"`` with its Wilson interval, and for every changed world
        ``METRIC_loss`` (percentage points, standard minus changed, positive = worse) with its
        paired interval.
    """

    config: RobustnessConfig
    records: list[Record] = field(default_factory=list)

    def find(self, method: str, metric: str, world: str) -> Record | None:
        """The record of one figure, or None."""
        for r in self.records:
            if (r.method, r.metric, r.dataset) == (method, metric, f"robustness:{world}"):
                return r
        return None


def _per_frame(scores: FrameScores, metric: str) -> np.ndarray | None:
    """Per-frame share correct of a metric, shape (N,); None when the method lacks it."""
    if metric == "ball_presence":
        return scores.ball_presence_ok.astype(float)
    if metric == "ball_location":
        return scores.ball_location_ok.astype(float)
    if metric == "pixel_accuracy":
        if scores.confusion is None:
            return None
        right = np.trace(scores.confusion, axis1=1, axis2=2)
        return right / scores.confusion.sum(axis=(1, 2))
    raise InputError(f"unknown robustness metric {metric!r}; known: {ROBUSTNESS_METRICS}")


def _test_frames(change: WorldChange, config: RobustnessConfig) -> FrameSet:
    return large_test(
        config.seed,
        n=config.n_frames,
        camera_seed=change.camera_seed,
        mix=change.mix,
        world=change.world,
    )


def run_robustness(
    config: RobustnessConfig | None = None,
    quiet: bool = False,
    fitted: Mapping[str, Recogniser] | None = None,
) -> RobustnessResult:
    """Fit every method on the standard world's ``paper-train`` and score it in every world.

    Parameters
    ----------
    config : RobustnessConfig, optional
        Sizes, seeds, methods and worlds; the defaults are ``linescan benchmark --robustness``'s.
    quiet : bool
        No progress bar.
    fitted : mapping of str to Recogniser, optional
        Recognisers to score as they are (e.g. a shipped model) instead of fitting the method of
        that name on ``paper-train``; keys must be among ``config.methods``.

    Returns
    -------
    RobustnessResult

    Raises
    ------
    InputError
        On a ``fitted`` key that is not one of the methods, or a recogniser that is not fitted.
    """
    config = config or RobustnessConfig()
    given = dict(fitted or {})
    stray = sorted(set(given) - set(config.methods))
    if stray:
        raise InputError(f"fitted recognisers {stray} are not among the methods {config.methods}")
    unfitted = sorted(name for name, r in given.items() if not r.is_fitted())
    if unfitted:
        raise InputError(f"fitted recognisers {unfitted} are not fitted")
    result = RobustnessResult(config)
    train = paper_train(config.train_seed)
    standard = config.changes[0].name
    with Progress(quiet=quiet) as bar:
        task = bar.add_task("robustness", len(config.changes) * len(config.methods))
        recognisers = {}
        for method in config.methods:
            bar.describe(task, f"fitting {method}")
            recognisers[method] = given.get(method) or fit_recogniser(method, train)
        baseline: dict[tuple[str, str], np.ndarray] = {}
        for change in config.changes:
            frames = _test_frames(change, config)
            for method in config.methods:
                bar.describe(task, f"{change.name}: {method}")
                scores = score_set(frames, predict_set(recognisers[method], frames))
                dataset = f"robustness:{change.name}"
                wanted = [m for m in summarise(scores) if m.name in ROBUSTNESS_METRICS]
                for m in wanted:
                    result.records.append(
                        Record(method, m.name, dataset, config.seed, m.value, m.low, m.high, n=m.n)
                    )
                    per_frame = _per_frame(scores, m.name)
                    if change.name == standard:
                        baseline[method, m.name] = per_frame
                        continue
                    loss, low, high = paired_loss(baseline[method, m.name], per_frame)
                    result.records.append(
                        Record(
                            method,
                            f"{m.name}_loss",
                            dataset,
                            config.seed,
                            loss,
                            low,
                            high,
                            n=per_frame.size,
                        )
                    )
                bar.advance(task)
    return result
