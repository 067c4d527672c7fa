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

from linescan.errors import InputError
from linescan.jit import jit, kernel
from linescan.labels import Label
from linescan.paper import FIGURE_9_MAX
from linescan.perception.base import check_number
from linescan.perception.edges import DEFAULT_EDGE_THRESHOLD, RegionRecogniser, Regions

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
PAPER_MAX = FIGURE_9_MAX


@jit(inline=True)
def _terms(x, max_value):  # pragma: no cover - compiled
    """SMALL, MEDIUM and BIG of one value on [0, Max] (membership.small_medium_big's formulas).

    A left shoulder 0..half, a triangle 0..half..max and a right shoulder half..max, written
    with the same operations so that the two agree to the bit.
    """
    half = 0.5 * max_value
    small = min(max((half - x) / (half - 0.0), 0.0), 1.0)
    medium = min(max(min((x - 0.0) / (half - 0.0), (max_value - x) / (max_value - half)), 0.0), 1.0)
    big = min(max((x - half) / (max_value - half), 0.0), 1.0)
    return small, medium, big


@jit(inline=True)
def _rules(mean, std, version, mean_max, std_max):  # pragma: no cover - compiled
    """Figure 8's rules for one region: the (GOAL, WALL, BALL) strengths."""
    mean_small, mean_medium, mean_big = _terms(mean, mean_max)
    std_small, std_medium, std_big = _terms(std, std_max)
    if version == 1:
        # Version 1 defines SMALL only: NOT SMALL is 1 - SMALL, and STDEV BIG is NOT SMALL.
        return (
            min(mean_small, std_small),
            min(1.0 - mean_small, std_small),
            min(1.0 - mean_small, 1.0 - std_small),
        )
    # Version 3's ball rule: STDEV is (BIG OR MEDIUM), OR = max.
    ball_std = std_big if version == 2 else max(std_big, std_medium)
    return mean_small, min(mean_big, std_medium), min(mean_medium, ball_std)


@jit(inline=True)
def _defuzzified(goal, wall, ball, outputs, argmax, no_rule):  # pragma: no cover - compiled
    """One region's label from its (GOAL, WALL, BALL) rule strengths; ``outputs`` in that order.

    Weighted: ``floor(sum(w * z) / sum(w) + 0.5)``; argmax: the output of the strongest rule,
    the first of equally strong ones in Figure 8's order; ``no_rule`` where no rule fires.
    """
    total = goal + wall + ball
    if total <= 0.0:
        return no_rule
    if argmax:
        if goal >= wall and goal >= ball:
            return outputs[0]
        return outputs[1] if wall >= ball else outputs[2]
    return np.floor((goal * outputs[0] + wall * outputs[1] + ball * outputs[2]) / total + 0.5)


@jit
def _strengths_kernel(mean, std, version, mean_max, std_max, out):  # pragma: no cover
    for r in range(mean.shape[0]):
        out[r, 0], out[r, 1], out[r, 2] = _rules(mean[r], std[r], version, mean_max, std_max)


@jit
def _defuzzify_kernel(strengths, outputs, argmax, no_rule, labels):  # pragma: no cover
    for r in range(strengths.shape[0]):
        goal, wall, ball = strengths[r, 0], strengths[r, 1], strengths[r, 2]
        labels[r] = _defuzzified(goal, wall, ball, outputs, argmax, no_rule)


@jit
def _label_kernel(  # pragma: no cover - compiled
    mean, std, version, mean_max, std_max, outputs, argmax, no_rule, labels
):
    # The two steps fused, with no (R, 3) array between them.
    for r in range(mean.shape[0]):
        goal, wall, ball = _rules(mean[r], std[r], version, mean_max, std_max)
        labels[r] = _defuzzified(goal, wall, ball, outputs, argmax, no_rule)


def rule_strengths(
    mean: np.ndarray,
    std: np.ndarray,
    version: int,
    mean_max: float,
    std_max: float,
    backend: str = "auto",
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
    backend : {"auto", "numba", "python"}
        Whether the kernel runs compiled or interpreted (:data:`~linescan.jit.BACKENDS`).

    Returns
    -------
    numpy.ndarray of float, shape (R, 3)
        Strengths of the GOAL, WALL and BALL rules, in that order (:data:`RULE_OUTPUTS`).
    """
    if isinstance(version, bool) or version not in VERSIONS:
        raise InputError(f"version must be one of {VERSIONS}; got {version!r}")
    mean = np.ascontiguousarray(mean, dtype=np.float64)
    std = np.ascontiguousarray(std, dtype=np.float64)
    out = np.empty((mean.shape[0], len(RULE_OUTPUTS)))
    kernel(_strengths_kernel, backend)(
        mean, std, int(version), float(mean_max), float(std_max), out
    )
    return out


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


def defuzzify_strengths(
    strengths: np.ndarray, method: str = "weighted", backend: str = "auto"
) -> np.ndarray:
    """Label codes from rule strengths.

    Parameters
    ----------
    strengths : numpy.ndarray of float, shape (R, 3)
        Rule strengths in :data:`RULE_OUTPUTS` order.
    method : {"weighted", "argmax"}
        ``"weighted"``: the Takagi-Sugeno output ``sum(w * z) / sum(w)``, rounded half up to
        the nearest label code; ``"argmax"``: the output of the strongest rule (the first of
        equally strong ones).
    backend : {"auto", "numba", "python"}
        Whether the kernel runs compiled or interpreted (:data:`~linescan.jit.BACKENDS`).

    Returns
    -------
    numpy.ndarray of int8, shape (R,)
        :data:`NO_RULE_LABEL` where every strength is zero.
    """
    if method not in DEFUZZIFIERS:
        raise InputError(f"defuzzify must be one of {DEFUZZIFIERS}; got {method!r}")
    strengths = np.ascontiguousarray(strengths, dtype=np.float64)
    labels = np.empty(strengths.shape[0], dtype=np.int8)
    kernel(_defuzzify_kernel, backend)(
        strengths, RULE_OUTPUTS, method == "argmax", int(NO_RULE_LABEL), labels
    )
    return labels


#: The largest MEAN and STDEV a region of pixels on [0, 1] can have: a ``Max`` above them
#: would leave the top of its membership functions out of reach.
_MEAN_TOP = (1.0, "a region's mean is at most 1")
_STD_TOP = (0.5, "a region's standard deviation is at most 0.5")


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
    backend : {"auto", "numba", "python"}
        Whether the kernels run compiled or interpreted (:data:`~linescan.jit.BACKENDS`).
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
        self.check_params()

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
        given = (
            ("mean_max", self.mean_max, paper_mean, _MEAN_TOP),
            ("std_max", self.std_max, paper_std, _STD_TOP),
        )
        return tuple(  # type: ignore[return-value]
            paper
            if value is None
            else check_number(
                self.name, name, value, minimum=0.0, maximum=top, strict=True, meaning=meaning
            )
            for name, value, paper, (top, meaning) in given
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
        return rule_strengths(
            regions.mean, regions.std, self.version, mean_max, std_max, self.backend
        )

    def label_regions(self, regions: Regions) -> np.ndarray:
        """The label of each region, shape (R,): :meth:`strengths` then the defuzzifier."""
        mean_max, std_max = self.max_values()
        labels = np.empty(regions.mean.shape[0], dtype=np.int8)
        kernel(_label_kernel, self.backend)(
            np.ascontiguousarray(regions.mean, dtype=np.float64),
            np.ascontiguousarray(regions.std, dtype=np.float64),
            int(self.version),
            mean_max,
            std_max,
            RULE_OUTPUTS,
            self.defuzzify == "argmax",
            int(NO_RULE_LABEL),
            labels,
        )
        return labels
