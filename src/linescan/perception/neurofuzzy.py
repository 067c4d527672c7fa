"""A neuro-fuzzy recogniser: the hybrid the paper's conclusion asks for (sections V and VI).

Three steps, each one answer to a weakness the paper names:

1. **Features with context.** Each region of :func:`~linescan.perception.edges.find_regions`
   is described by the fuzzy expert system's (MEAN, STDEV) and by what its rules cannot see:
   the region's width, its contrast to the left and right neighbours, whether it touches the
   image border, and how far it lies below the brightest region of its frame ("a near ball is
   brighter than a far wall, but not as bright as the wall when they are equidistant").
   Features are standardised with the mean and spread learned in ``fit``.
2. **A learned zero-order Takagi-Sugeno system** (ANFIS). Rule ``k`` reads "if feature 1 is
   about ``c[k, 1]`` and ... and feature d is about ``c[k, d]`` then the class scores are
   ``z[k]``", with a Gaussian membership function per rule and feature, AND as the product,
   and the rules' normalised firing strengths averaging the consequents. A softmax turns the
   scores into class probabilities. Centres, widths and consequents are fitted by full-batch
   gradient descent (Adam) on the class-balanced cross-entropy of the ``paper-train`` regions,
   each labelled by the majority true label of its pixels.
3. **The one-ball filter** the paper proposes: runs of adjacent BALL regions count as one ball
   (so the two halves of a ball split by a false middle edge stay together), the run with the
   highest ball probability is kept and every other ball region becomes WALL.

Why a rule has its own membership function per feature (a scatter partition) rather than a
grid of shared terms: with seven features a grid of even three terms each is 3**7 = 2187 rules
for some 900 training regions; a dozen rules placed on the data, as ANFIS does with clustered
rules, fit in well under a second and each still reads as one "if ... then" line
(:meth:`NeuroFuzzyRecogniser.rules`).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from linescan.cameras import K213
from linescan.errors import InputError, NotFittedError
from linescan.jit import jit, kernel
from linescan.labels import Label
from linescan.limits import LIMITS
from linescan.perception.base import StateField, check_number
from linescan.perception.distance import attach_ball_distance
from linescan.perception.edges import (
    RegionRecogniser,
    Regions,
    find_regions,
    paint_regions,
    per_frame,
)
from linescan.perception.optim import Adam
from linescan.representations.percept import Percept
from linescan.validation import as_count, as_seed

__all__ = [
    "CLASSES",
    "CLASSES_WITH_ROBOT",
    "EDGE_THRESHOLD",
    "FEATURE_SETS",
    "NeuroFuzzyRecogniser",
    "TSKModel",
    "one_ball_filter",
    "region_features",
    "region_targets",
    "train_adam",
]

#: Default edge threshold: lower than the paper methods' 0.2, because the edges of a turning
#: robot's blurred image are soft; the extra false edges cut balls and walls into pieces, which
#: the classifier labels one by one and the one-ball filter keeps together. The validation-set
#: figures it was chosen on are in ``docs/paper.md`` ("Measurements behind the defaults").
EDGE_THRESHOLD = 0.15

#: Classes the system tells apart, in the order of its score columns (a ROBOT pixel counts as
#: WALL: both are flat surfaces, and the paper's rules know no robot).
CLASSES = (Label.WALL, Label.BALL, Label.GOAL)
#: The classes with ``robots=True``: ROBOT gets a score column of its own.
CLASSES_WITH_ROBOT = (*CLASSES, Label.ROBOT)
_BALL = CLASSES.index(Label.BALL)

#: Feature sets by name: ``"context"`` (the default) and ``"mean-std"`` (the FES inputs only,
#: for the ablation of what context buys).
FEATURE_SETS: dict[str, tuple[str, ...]] = {
    "context": (
        "mean",
        "std",
        "width",
        "left_contrast",
        "right_contrast",
        "at_border",
        "below_brightest",
    ),
    "mean-std": ("mean", "std"),
}


# -- step 1: features -------------------------------------------------------------------------
def region_features(regions: Regions, names: tuple[str, ...]) -> np.ndarray:
    """Per-region features, vectorised over every region of the batch.

    Parameters
    ----------
    regions : Regions
        The regions of N frames (R in all).
    names : tuple of str
        Which features, in order, from ``FEATURE_SETS["context"]``:
        ``mean``, ``std`` (pixels on [0, 1]); ``width`` (the angle the region spans, its
        pixels times the camera's mean pitch, as a fraction of the K213's 36° field: pixels /
        64 on the K213, the same angle on any camera); ``left_contrast`` and
        ``right_contrast`` (own mean minus the neighbour's, 0 where there is no neighbour);
        ``at_border`` (1.0 where the region touches the image's first or last pixel);
        ``below_brightest`` (the frame's brightest region mean minus this one's).

    Returns
    -------
    numpy.ndarray of float64, shape (R, len(names))
    """
    mean = regions.mean
    camera = regions.camera
    first_of_frame = regions.first == 0
    last_of_frame = regions.last == camera.n_pixels - 1
    columns = {}
    for name in names:
        if name == "mean":
            columns[name] = mean
        elif name == "std":
            columns[name] = regions.std
        elif name == "width":
            # (pixels / n) · (fov / 36°): exactly pixels / 64 on the K213, whose factor is 1
            columns[name] = (regions.width / camera.n_pixels) * (camera.fov / K213.fov)
        elif name == "left_contrast":
            left = np.concatenate((mean[:1], mean[:-1]))  # region r-1; masked where r opens a frame
            columns[name] = np.where(first_of_frame, 0.0, mean - left)
        elif name == "right_contrast":
            right = np.concatenate((mean[1:], mean[-1:]))
            columns[name] = np.where(last_of_frame, 0.0, mean - right)
        elif name == "at_border":
            columns[name] = (first_of_frame | last_of_frame).astype(np.float64)
        elif name == "below_brightest":
            brightest = per_frame(np.maximum, mean, regions)
            columns[name] = brightest[regions.frame] - mean
        else:
            raise InputError(f"unknown region feature {name!r}")
    return np.stack([columns[name] for name in names], axis=1)


def region_targets(
    regions: Regions, labels: np.ndarray, classes: tuple[Label, ...] = CLASSES
) -> np.ndarray:
    """Class index (into ``classes``) of each region: the majority true label of its pixels.

    Parameters
    ----------
    regions : Regions
        The regions of N frames (R in all).
    labels : numpy.ndarray of int, shape (N, 64)
        True per-pixel label codes (ROBOT counts as WALL where ``classes`` has no ROBOT).
    classes : tuple of Label
        :data:`CLASSES` or :data:`CLASSES_WITH_ROBOT`.

    Returns
    -------
    numpy.ndarray of int64, shape (R,)
        A tie goes to the class listed first in ``classes``.
    """
    code_to_class = np.array(
        [classes.index(c if c in classes else Label.WALL) for c in Label], dtype=np.int64
    )
    pixel_class = code_to_class[np.asarray(labels, dtype=np.int64)].ravel()
    pixel_region = regions.pixel_region.ravel()
    n_regions, n_classes = regions.first.shape[0], len(classes)
    votes = np.bincount(pixel_region * n_classes + pixel_class, minlength=n_regions * n_classes)
    return np.argmax(votes.reshape(n_regions, n_classes), axis=1)


# -- step 2: the Takagi-Sugeno system ---------------------------------------------------------
class TSKModel:
    """A zero-order Takagi-Sugeno system with Gaussian memberships and softmax class scores.

    Layers, for R inputs of d features, K rules and C classes:

    - membership: ``mu[r, k, j] = exp(-((x[r, j] - centre[k, j]) / width[k, j])**2 / 2)``;
    - firing (AND = product): ``log w[r, k] = sum_j log mu[r, k, j]``, shape (R, K);
    - normalisation: ``wn = w / sum_k w`` (a softmax of ``log w``, safe far from every rule);
    - consequents: ``scores = wn @ consequent``, (R, K) @ (K, C) -> (R, C);
    - output: ``p = softmax(scores)``, shape (R, C).

    Parameters
    ----------
    centre, log_width : numpy.ndarray of float64, shape (K, d)
        Membership centres and log widths (in standardised feature units).
    consequent : numpy.ndarray of float64, shape (K, C)
        Class scores of each rule.
    """

    def __init__(self, centre: np.ndarray, log_width: np.ndarray, consequent: np.ndarray) -> None:
        self.centre = centre
        self.log_width = log_width
        self.consequent = consequent

    def scores(self, x: np.ndarray, backend: str = "auto") -> np.ndarray:
        """Class scores before the softmax, (R, d) -> (R, C) (the one forward pass).

        ``backend`` says whether the kernel runs compiled or interpreted
        (:data:`~linescan.jit.BACKENDS`).
        """
        forward = kernel(_scores_kernel, backend)
        return forward(
            np.ascontiguousarray(x, dtype=np.float64),
            self.centre,
            np.exp(-self.log_width),
            self.consequent,
        )

    def probabilities(self, x: np.ndarray, backend: str = "auto") -> np.ndarray:
        """Class probabilities, (R, d) -> (R, C)."""
        return _softmax(self.scores(x, backend))

    def loss_and_gradients(
        self, x: np.ndarray, target: np.ndarray, weight: np.ndarray
    ) -> tuple[float, tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Weighted mean cross-entropy and its gradients (centre, log_width, consequent).

        Training keeps the forward pass's intermediates (the scaled distances ``z``, the
        firing strengths) for the backward pass, so it runs its own vectorised forward pass;
        the tests check it against :meth:`scores`.

        Parameters
        ----------
        x : numpy.ndarray of float64, shape (R, d)
            Standardised features.
        target : numpy.ndarray of int, shape (R,)
            Class index of each input.
        weight : numpy.ndarray of float64, shape (R,)
            Weight of each input in the mean; should sum to 1.
        """
        z = (x[:, np.newaxis, :] - self.centre) * np.exp(-self.log_width)  # (R, K, d)
        log_firing = -0.5 * np.einsum("rkd,rkd->rk", z, z)
        firing = _softmax(log_firing)  # (R, K), normalised
        p = _softmax(firing @ self.consequent)  # (R, C)
        rows = np.arange(x.shape[0])
        loss = float(-np.sum(weight * np.log(p[rows, target] + 1e-300)))
        d_scores = p.copy()
        d_scores[rows, target] -= 1.0
        d_scores *= weight[:, np.newaxis]  # (R, C)
        d_consequent = firing.T @ d_scores  # (K, C)
        d_firing = d_scores @ self.consequent.T  # (R, K)
        # back through the normalising softmax
        d_log_firing = firing * (d_firing - np.sum(firing * d_firing, axis=1, keepdims=True))
        # d log_firing / d centre = z / width; d log_firing / d log_width = z**2
        d_centre = np.einsum("rk,rkd->kd", d_log_firing, z) * np.exp(-self.log_width)
        d_log_width = np.einsum("rk,rkd->kd", d_log_firing, z * z)
        return loss, (d_centre, d_log_width, d_consequent)


@jit
def _scores_kernel(x, centre, inverse_width, consequent):  # pragma: no cover - compiled
    # The forward pass region by region (no (R, K, d) temporaries): log firing strengths, their
    # maximum subtracted (safe far from every rule), normalised, times the consequents.
    n_regions, n_features = x.shape
    n_rules, n_classes = consequent.shape
    scores = np.zeros((n_regions, n_classes))
    log_firing = np.empty(n_rules)
    for r in range(n_regions):
        top = -np.inf
        for k in range(n_rules):
            total = 0.0
            for j in range(n_features):
                z = (x[r, j] - centre[k, j]) * inverse_width[k, j]
                total += z * z
            log_firing[k] = -0.5 * total
            top = max(top, log_firing[k])
        norm = 0.0
        for k in range(n_rules):
            w = np.exp(log_firing[k] - top)
            norm += w
            for c in range(n_classes):
                scores[r, c] += w * consequent[k, c]
        for c in range(n_classes):
            scores[r, c] /= norm
    return scores


def _softmax(a: np.ndarray) -> np.ndarray:
    e = np.exp(a - a.max(axis=1, keepdims=True))
    return e / e.sum(axis=1, keepdims=True)


def train_adam(
    model: TSKModel,
    x: np.ndarray,
    target: np.ndarray,
    weight: np.ndarray,
    *,
    n_steps: int,
    learning_rate: float,
) -> float:
    """Fit ``model`` in place by full-batch Adam; return the final training loss.

    The usual Adam constants (beta1 0.9, beta2 0.999, eps 1e-8); no randomness, so the same
    start gives the same weights.
    """
    optimiser = Adam((model.centre, model.log_width, model.consequent), learning_rate)
    loss = float("nan")
    for _ in range(n_steps):
        loss, grads = model.loss_and_gradients(x, target, weight)
        optimiser.step(grads)
    return loss


# -- step 3: the one-ball filter --------------------------------------------------------------
def one_ball_filter(
    regions: Regions,
    region_class: np.ndarray,
    ball_probability: np.ndarray,
) -> np.ndarray:
    """Keep one ball per frame: the run of adjacent BALL regions with the highest probability.

    Parameters
    ----------
    regions : Regions
        The regions of N frames (R in all).
    region_class : numpy.ndarray of int, shape (R,)
        Label code of each region (WALL, BALL, GOAL).
    ball_probability : numpy.ndarray of float, shape (R,)
        Each region's ball probability; a run scores its highest.
    Returns
    -------
    numpy.ndarray of int8, shape (R,)
        The labels with at most one run of BALL regions per frame; other ball regions are WALL.
    """
    labels = np.asarray(region_class, dtype=np.int8).copy()
    is_ball = labels == Label.BALL
    if not is_ball.any():
        return labels
    # A run starts at a ball region that opens its frame or follows a non-ball region.
    opens_frame = regions.first == 0
    follows_ball = np.concatenate(([False], is_ball[:-1]))
    starts = is_ball & (opens_frame | ~follows_ball)
    run_of_region = np.cumsum(starts) - 1  # (R,): run index, meaningful where is_ball
    ball_regions = np.flatnonzero(is_ball)
    ball_runs = run_of_region[ball_regions]
    n_runs = int(starts.sum())
    run_score = np.full(n_runs, -np.inf)
    np.maximum.at(run_score, ball_runs, ball_probability[ball_regions])
    run_frame = regions.frame[starts]
    # Best run of each frame: sort by (frame, -score), take the first of each frame.
    order = np.lexsort((-run_score, run_frame))
    sorted_frame = run_frame[order]
    best_of_frame = order[np.concatenate(([True], sorted_frame[1:] != sorted_frame[:-1]))]
    keep = np.zeros(n_runs, dtype=bool)
    keep[best_of_frame] = True
    labels[ball_regions[~keep[ball_runs]]] = Label.WALL
    return labels


# -- the recogniser ---------------------------------------------------------------------------


class NeuroFuzzyRecogniser(RegionRecogniser):
    """Regions classified by a learned Takagi-Sugeno system on contextual features, then one ball.

    Parameters
    ----------
    n_rules : int
        Rules of the Takagi-Sugeno system (each with one Gaussian per feature).
    n_steps : int
        Full-batch Adam steps of training.
    learning_rate : float
        Adam step size.
    features : {"context", "mean-std"}
        Feature set (:data:`FEATURE_SETS`).
    one_ball : bool
        Whether the one-ball filter runs after classification.
    seed : int
        Seed of the initial rule centres; the same seed gives the same weights.
    edge_threshold : float
        Least filter-response peak accepted as an edge.
    backend : {"auto", "numba", "python"}
        Whether the kernels run compiled or interpreted (:data:`~linescan.jit.BACKENDS`).
    robots : bool
        Whether ROBOT is a class of its own (:data:`CLASSES_WITH_ROBOT`), to be learned from
        frames with opponents; by default a robot's regions count as wall (:data:`CLASSES`), as
        for the paper's training set, which has none.

    Attributes
    ----------
    feature_mean_, feature_scale_ : numpy.ndarray of float64, shape (d,)
        Standardisation of the features, learned on the training regions.
    centre_, log_width_ : numpy.ndarray of float64, shape (n_rules, d)
        Membership centres and log widths, in standardised units.
    consequent_ : numpy.ndarray of float64, shape (n_rules, C)
        Class scores of each rule, columns as :attr:`classes` (C = 3, or 4 with ``robots``).
    training_loss_ : float
        Class-balanced cross-entropy on the training regions, as computed for the last step
        (before its update).
    """

    name: ClassVar[str] = "neuro-fuzzy"
    learns: ClassVar[bool] = True

    def __init__(
        self,
        *,
        n_rules: int = 12,
        n_steps: int = 300,
        learning_rate: float = 0.05,
        features: str = "context",
        one_ball: bool = True,
        seed: int = 0,
        edge_threshold: float = EDGE_THRESHOLD,
        backend: str = "auto",
        robots: bool = False,
    ) -> None:
        super().__init__(edge_threshold=edge_threshold, backend=backend)
        self.robots = robots
        self.n_rules = n_rules
        self.n_steps = n_steps
        self.learning_rate = learning_rate
        self.features = features
        self.one_ball = one_ball
        self.seed = seed
        self.check_params()

    # -- hyper-parameters and state ---------------------------------------------------------
    def check_params(self) -> None:
        """Check every hyper-parameter."""
        super().check_params()
        as_count(self.n_rules, f"{self.name}: n_rules", minimum=1, maximum=LIMITS.max_units)
        as_count(self.n_steps, f"{self.name}: n_steps", minimum=1, maximum=LIMITS.max_epochs)
        check_number(self.name, "learning_rate", self.learning_rate, minimum=0.0, strict=True)
        if not isinstance(self.features, str) or self.features not in FEATURE_SETS:
            raise InputError(
                f"{self.name}: features must be one of {tuple(FEATURE_SETS)}; got {self.features!r}"
            )
        for flag in ("one_ball", "robots"):
            if not isinstance(getattr(self, flag), bool | np.bool_):
                raise InputError(
                    f"{self.name}: {flag} must be true or false; got {getattr(self, flag)!r}"
                )
        as_seed(self.seed, f"{self.name}: seed")

    @property
    def classes(self) -> tuple[Label, ...]:
        """The classes of the score columns: :data:`CLASSES`, with ROBOT when ``robots``."""
        return CLASSES_WITH_ROBOT if self.robots else CLASSES

    @property
    def feature_names(self) -> tuple[str, ...]:
        """The features in force, in column order."""
        return FEATURE_SETS[self.features]

    #: The learned arrays, of shapes (d,), (d,), (K, d), (K, d), (K, C), and the loss. Values
    #: that no fit makes but that would overflow in prediction (widths beyond e^±20, feature
    #: scales below 1e-12) are refused.
    state_fields: ClassVar[dict[str, StateField]] = {
        "feature_mean_": StateField(shape=("d",)),
        "feature_scale_": StateField(shape=("d",), low=1e-12),
        "centre_": StateField(shape=("K", "d")),
        "log_width_": StateField(shape=("K", "d"), low=-20.0, high=20.0),
        "consequent_": StateField(shape=("K", "C")),
        "training_loss_": StateField(low=0.0),
    }

    def state_sizes(self) -> dict[str, int]:
        """``d`` features, ``K`` rules and ``C`` classes of the state's shapes."""
        return {"d": len(self.feature_names), "K": int(self.n_rules), "C": len(self.classes)}

    # -- learning ---------------------------------------------------------------------------
    def model(self) -> TSKModel:
        """The learned Takagi-Sugeno system (views of the learned arrays)."""
        return TSKModel(self.centre_, self.log_width_, self.consequent_)

    def _standardise(self, features: np.ndarray) -> np.ndarray:
        return (features - self.feature_mean_) / self.feature_scale_

    def _fit(self, scanlines: np.ndarray, labels: np.ndarray) -> None:
        if scanlines.shape[0] == 0:
            raise InputError(f"{self.name}: fit needs at least one frame")
        rng = np.random.default_rng(self.seed)
        regions = find_regions(scanlines, self.edge_threshold, self.backend, self.camera)
        features = region_features(regions, self.feature_names)
        target = region_targets(regions, labels, self.classes)
        self.feature_mean_ = features.mean(axis=0)
        spread = features.std(axis=0)
        self.feature_scale_ = np.where(spread > 1e-6, spread, 1.0)
        x = self._standardise(features)
        # Each class weighs the same in the loss, whatever its number of regions (a few
        # dozen ball regions against hundreds of wall regions).
        counts = np.bincount(target, minlength=len(self.classes)).astype(np.float64)
        weight = 1.0 / counts[target]
        weight /= weight.sum()
        model = self._initial_model(x, target, rng)
        self.training_loss_ = train_adam(
            model,
            x,
            target,
            weight,
            n_steps=int(self.n_steps),
            learning_rate=float(self.learning_rate),
        )
        self.centre_, self.log_width_, self.consequent_ = (
            model.centre,
            model.log_width,
            model.consequent,
        )
        if not np.isfinite(self.training_loss_):
            raise InputError(
                f"{self.name}: training diverged (loss {self.training_loss_}); "
                f"lower learning_rate (now {self.learning_rate})"
            )
        self.check_state()

    def _initial_model(
        self, x: np.ndarray, target: np.ndarray, rng: np.random.Generator
    ) -> TSKModel:
        """Rules centred on training regions drawn class by class, in turn (seeded).

        Rule k starts on a region of class ``k mod C`` (any region where that class has none),
        with unit widths and a consequent that says that class.
        """
        n_classes = len(self.classes)
        rule_class = np.arange(self.n_rules) % n_classes
        centre = np.empty((self.n_rules, x.shape[1]))
        for k, cls in enumerate(rule_class):
            pool = np.flatnonzero(target == cls)
            if pool.size == 0:
                pool = np.arange(x.shape[0])
            centre[k] = x[rng.choice(pool)]
        log_width = np.zeros_like(centre)
        consequent = 2.0 * np.eye(n_classes)[rule_class] - 1.0
        return TSKModel(centre, log_width, consequent)

    # -- prediction -------------------------------------------------------------------------
    def probabilities(self, regions: Regions) -> np.ndarray:
        """Class probabilities of each region, shape (R, C), columns as :attr:`classes`."""
        x = self._standardise(region_features(regions, self.feature_names))
        return self.model().probabilities(x, self.backend)

    def predict_with_ball_probability(self, scanlines: object) -> tuple[Percept, np.ndarray]:
        """:meth:`predict` (of the fitted camera) and each pixel's probability of being ball
        (its region's), from one pass over the regions: the optional evidence hook of
        :class:`~linescan.modeling.tracking.TrackingRecogniser`.

        Returns
        -------
        tuple of Percept and numpy.ndarray of float, shape (N, 64)
        """
        if not self.is_fitted():
            raise NotFittedError(f"{self.name} must be fitted before predict")
        self.check_params()
        regions = self.regions(scanlines)
        labels, ball = self._labels_and_ball_probability(regions)
        percept = Percept.from_labels(paint_regions(regions, labels), camera=self.camera)
        percept = attach_ball_distance(percept, self.ball_distance.for_camera(self.camera))
        return percept, regions.paint(ball)

    def label_regions(self, regions: Regions) -> np.ndarray:
        """The label of each region, shape (R,): most probable class, then the one-ball filter."""
        return self._labels_and_ball_probability(regions)[0]

    def _labels_and_ball_probability(self, regions: Regions) -> tuple[np.ndarray, np.ndarray]:
        x = self._standardise(region_features(regions, self.feature_names))
        scores = self.model().scores(x, self.backend)
        region_class = np.array(self.classes, dtype=np.int8)[np.argmax(scores, axis=1)]
        # Softmax of the ball column only: p_ball = 1 / sum_c exp(score_c - score_ball).
        ball_probability = 1.0 / np.exp(scores - scores[:, _BALL : _BALL + 1]).sum(axis=1)
        if not self.one_ball:
            return region_class, ball_probability
        return one_ball_filter(regions, region_class, ball_probability), ball_probability

    def rules(self) -> list[str]:
        """The learned rules as text, one line each, in the features' own units."""
        names = self.feature_names
        centre = self.centre_ * self.feature_scale_ + self.feature_mean_
        width = np.exp(self.log_width_) * self.feature_scale_
        lines = []
        for k in range(self.n_rules):
            terms = " and ".join(
                f"{n} is about {c:.2f}±{w:.2f}"
                for n, c, w in zip(names, centre[k], width[k], strict=True)
            )
            scores = ", ".join(
                f"{cls.name} {s:+.1f}"
                for cls, s in zip(self.classes, self.consequent_[k], strict=True)
            )
            lines.append(f"rule {k + 1}: if {terms} then {scores}")
        return lines
