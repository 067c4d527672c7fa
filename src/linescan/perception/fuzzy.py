"""The fuzzy expert systems of section IV.3: versions 1, 2 and 3 (Figures 8 and 9).

Each region of :mod:`linescan.perception.edges` is classified from its (MEAN, STDEV) by a
zero-order Takagi-Sugeno system whose three rules are those of Figure 8, with AND = min,
OR = max and NOT = 1 - x, and the membership functions of :mod:`linescan.perception.membership`:

- version 1: "if MEAN is SMALL AND STDEV is SMALL then GOAL; if MEAN is NOT SMALL AND STDEV is
  SMALL then WALL; if MEAN is NOT SMALL AND STDEV is BIG then BALL", with MEAN on [0, M = 1] and
  STDEV on [0, Max = 0.1]. Version 1 defines SMALL only, so its STDEV BIG is NOT SMALL;
- version 2: "if MEAN is SMALL then GOAL; if MEAN is BIG AND STDEV is MEDIUM then WALL; if MEAN
  is MEDIUM AND STDEV is BIG then BALL", MEAN on [0, 1], STDEV on [0, 0.07];
- version 3: version 2 with the ball rule "MEAN is MEDIUM AND STDEV is (BIG OR MEDIUM)".

Rule outputs are constants, the label codes WALL = 0, BALL = 1, GOAL = 2. The paper's
defuzzification (``"weighted"``) is the rules' weighted average, rounded half up to the nearest
code; ``"argmax"`` takes the output of the strongest rule (the first in Figure 8's order on a
tie). A region that no rule fires for (all strengths zero) is a wall.
"""

from __future__ import annotations

import numpy as np

from linescan._jit import jit
from linescan.errors import InputError
from linescan.labels import Label
from linescan.perception.base import check_number
from linescan.perception.edges import (
    DEFAULT_EDGE_THRESHOLD,
    RegionRecogniser,
    Regions,
    resolve_backend,
)
from linescan.perception.membership import (
    fuzzy_and,
    fuzzy_not,
    fuzzy_or,
    small_medium_big,
)

__all__ = [
    "DEFUZZIFIERS",
    "NO_RULE_LABEL",
    "PAPER_MAX",
    "RULE_OUTPUTS",
    "VERSIONS",
    "FuzzyRecogniser",
    "defuzzify_strengths",
    "rule_strengths",
    "sugeno_output",
]

#: The versions of Figure 8.
VERSIONS = (1, 2, 3)
#: Defuzzification methods: the paper's weighted average, or the strongest rule.
DEFUZZIFIERS = ("weighted", "argmax")
#: Constant output of each rule, in Figure 8's rule order (GOAL, WALL, BALL): the label codes.
RULE_OUTPUTS = np.array([Label.GOAL, Label.WALL, Label.BALL], dtype=np.float64)
#: Label of a region for which every rule strength is zero.
NO_RULE_LABEL = Label.WALL
#: The paper's (MEAN Max, STDEV Max) of each version (section IV.3, Figure 9).
PAPER_MAX = {1: (1.0, 0.1), 2: (1.0, 0.07), 3: (1.0, 0.07)}


def rule_strengths(
    mean: np.ndarray, std: np.ndarray, version: int, mean_max: float, std_max: float
) -> np.ndarray:
    """Firing strength of each of Figure 8's three rules.

    Parameters
    ----------
    mean, std : numpy.ndarray of float, shape (R,)
        Each region's mean and standard deviation (pixels on [0, 1]).
    version : {1, 2, 3}
        Which rule base.
    mean_max, std_max : float
        ``Max`` of MEAN and of STDEV (version 1: ``M`` and ``Max``).

    Returns
    -------
    numpy.ndarray of float, shape (R, 3)
        Strengths of the GOAL, WALL and BALL rules, in that order (:data:`RULE_OUTPUTS`).
    """
    mean_small, mean_medium, mean_big = small_medium_big(mean, mean_max)
    std_small, std_medium, std_big = small_medium_big(std, std_max)
    if version == 1:
        mean_not_small = fuzzy_not(mean_small)
        goal = fuzzy_and(mean_small, std_small)
        wall = fuzzy_and(mean_not_small, std_small)
        ball = fuzzy_and(mean_not_small, fuzzy_not(std_small))  # STDEV BIG = NOT SMALL
    elif version in (2, 3):
        goal = mean_small
        wall = fuzzy_and(mean_big, std_medium)
        ball_std = std_big if version == 2 else fuzzy_or(std_big, std_medium)
        ball = fuzzy_and(mean_medium, ball_std)
    else:
        raise InputError(f"version must be one of {VERSIONS}; got {version!r}")
    return np.stack([goal, wall, ball], axis=-1)


def sugeno_output(strengths: np.ndarray) -> np.ndarray:
    """The zero-order Takagi-Sugeno output ``sum(w * z) / sum(w)`` of each region.

    Parameters
    ----------
    strengths : numpy.ndarray of float, shape (R, 3)
        Rule strengths in :data:`RULE_OUTPUTS` order.

    Returns
    -------
    numpy.ndarray of float, shape (R,)
        The weighted average of the rule outputs; NaN where every strength is zero.
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        return (strengths @ RULE_OUTPUTS) / strengths.sum(axis=-1)


def defuzzify_strengths(strengths: np.ndarray, method: str = "weighted") -> np.ndarray:
    """Label codes from rule strengths.

    Parameters
    ----------
    strengths : numpy.ndarray of float, shape (R, 3)
        Rule strengths in :data:`RULE_OUTPUTS` order.
    method : {"weighted", "argmax"}
        ``"weighted"``: the Takagi-Sugeno output ``sum(w * z) / sum(w)``, rounded half up to
        the nearest label code; ``"argmax"``: the output of the strongest rule.

    Returns
    -------
    numpy.ndarray of int8, shape (R,)
        :data:`NO_RULE_LABEL` where every strength is zero.
    """
    fired = strengths.sum(axis=-1) > 0.0
    if method == "weighted":
        labels = np.floor(sugeno_output(strengths) + 0.5)
    elif method == "argmax":
        labels = RULE_OUTPUTS[np.argmax(strengths, axis=-1)]
    else:
        raise InputError(f"defuzzify must be one of {DEFUZZIFIERS}; got {method!r}")
    return np.where(fired, labels, NO_RULE_LABEL).astype(np.int8)


@jit
def _terms(x, max_value):  # pragma: no cover - compiled
    # small_medium_big's arithmetic, operation for operation (a left shoulder 0..half, a
    # triangle 0..half..max, a right shoulder half..max).
    half = 0.5 * max_value
    small = min(max((half - x) / (half - 0.0), 0.0), 1.0)
    medium = min(max(min((x - 0.0) / (half - 0.0), (max_value - x) / (max_value - half)), 0.0), 1.0)
    big = min(max((x - half) / (max_value - half), 0.0), 1.0)
    return small, medium, big


@jit
def _fuzzy_kernel(mean, std, version, mean_max, std_max, argmax, no_rule):  # pragma: no cover
    labels = np.empty(mean.shape[0], dtype=np.int8)
    for r in range(mean.shape[0]):
        mean_small, mean_medium, mean_big = _terms(mean[r], mean_max)
        std_small, std_medium, std_big = _terms(std[r], std_max)
        if version == 1:
            goal = min(mean_small, std_small)
            wall = min(1.0 - mean_small, std_small)
            ball = min(1.0 - mean_small, 1.0 - std_small)
        else:
            goal = mean_small
            wall = min(mean_big, std_medium)
            ball = min(mean_medium, std_big if version == 2 else max(std_big, std_medium))
        if goal + wall + ball <= 0.0:
            labels[r] = no_rule
        elif argmax:  # the first of equally strong rules, in Figure 8's order
            if goal >= wall and goal >= ball:
                labels[r] = 2
            elif wall >= ball:
                labels[r] = 0
            else:
                labels[r] = 1
        else:
            labels[r] = np.floor(
                (goal * 2.0 + wall * 0.0 + ball * 1.0) / (goal + wall + ball) + 0.5
            )
    return labels


class FuzzyRecogniser(RegionRecogniser):
    """A fuzzy expert system of Figure 8 applied to each region.

    Parameters
    ----------
    version : {1, 2, 3}
        The rule base and membership functions of Figure 8 (a), (b) or (c).
    defuzzify : {"weighted", "argmax"}
        The paper's weighted average rounded to a label code, or the strongest rule.
    mean_max, std_max : float, optional
        ``Max`` of MEAN and STDEV; None takes the paper's value for the version
        (:data:`PAPER_MAX`: 1 and 0.1 for version 1, 1 and 0.07 for versions 2 and 3).
    edge_threshold : float
        Least filter-response peak accepted as an edge.
    backend : {"auto", "numpy", "numba"}
        Implementation of the edge and region kernels.
    """

    def __init__(
        self,
        version: int = 2,
        defuzzify: str = "weighted",
        mean_max: float | None = None,
        std_max: float | None = None,
        edge_threshold: float = DEFAULT_EDGE_THRESHOLD,
        backend: str = "auto",
    ) -> None:
        super().__init__(edge_threshold=edge_threshold, backend=backend)
        self.version = version
        self.defuzzify = defuzzify
        self.mean_max = mean_max
        self.std_max = std_max

    @property
    def name(self) -> str:  # type: ignore[override]
        """``fuzzy-v1`` .. ``fuzzy-v3``, with ``-argmax`` for the argmax defuzzifier."""
        suffix = "-argmax" if self.defuzzify == "argmax" else ""
        return f"fuzzy-v{self.version}{suffix}"

    def max_values(self) -> tuple[float, float]:
        """The (MEAN Max, STDEV Max) in force: given values, or the paper's for the version."""
        if isinstance(self.version, bool) or self.version not in PAPER_MAX:
            raise InputError(f"version must be one of {VERSIONS}; got {self.version!r}")
        paper_mean, paper_std = PAPER_MAX[self.version]
        given = (("mean_max", self.mean_max, paper_mean), ("std_max", self.std_max, paper_std))
        return tuple(  # type: ignore[return-value]
            paper
            if value is None
            else check_number(self.name, name, value, minimum=0.0, strict=True)
            for name, value, paper in given
        )

    def check_params(self) -> None:
        """Check the edge threshold, backend, version, defuzzifier and the Max values."""
        super().check_params()
        self.max_values()
        if self.defuzzify not in DEFUZZIFIERS:
            raise InputError(f"defuzzify must be one of {DEFUZZIFIERS}; got {self.defuzzify!r}")

    def strengths(self, regions: Regions) -> np.ndarray:
        """Rule strengths of each region, shape (R, 3) (GOAL, WALL, BALL rules)."""
        mean_max, std_max = self.max_values()
        return rule_strengths(regions.mean, regions.std, self.version, mean_max, std_max)

    def label_regions(self, regions: Regions) -> np.ndarray:
        """The label of each region, shape (R,)."""
        if resolve_backend(self.backend) == "numba":
            mean_max, std_max = self.max_values()
            return _fuzzy_kernel(
                regions.mean,
                regions.std,
                int(self.version),
                mean_max,
                std_max,
                self.defuzzify == "argmax",
                int(NO_RULE_LABEL),
            )
        return defuzzify_strengths(self.strengths(regions), self.defuzzify)
