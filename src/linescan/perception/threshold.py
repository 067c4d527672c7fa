"""The threshold methods of section IV.1: Figure 6 (means only) and Figure 7 (with the std).

Both label the regions of :mod:`linescan.perception.edges` by the rules of the pseudo-code, in its
order, vectorised over all regions of all frames:

1. the number of objects of a frame is its number of regions, capped at three;
2. a region whose mean is below ``threshold1`` is the goal;
3. otherwise, with two objects: Figure 6 calls the region a wall when its mean is above
   ``threshold2``, else the ball; Figure 7 calls it the ball when its standard deviation (on the
   scale of ``std_scale``) is above ``std_threshold``, else a wall;
4. with three objects, of the regions not already the goal, the one with the highest mean is the
   wall and the others the ball (the goal test comes first in the pseudo-code, and "the other"
   of three objects is what is neither goal nor wall);
5. if more than one region of a frame is labelled ball, ball and wall labels swap in that frame.

A region that no rule labels (one object, mean at least ``threshold1``) is a wall: the field is
walled, and a single object filling the view is nearly always one.
"""

from __future__ import annotations

import numpy as np

from linescan.errors import InputError
from linescan.labels import Label
from linescan.paper import FIGURE_6_7
from linescan.perception.base import check_number
from linescan.perception.edges import (
    DEFAULT_EDGE_THRESHOLD,
    RegionRecogniser,
    Regions,
    per_frame,
)

__all__ = [
    "DEFAULT_STD_SCALE",
    "ThresholdRecogniser",
    "ThresholdStdRecogniser",
    "label_regions_threshold",
]

#: Factor that puts a region's standard deviation (pixels on [0, 1]) on the scale of Figure 7's
#: threshold 0.3: ``6 * std``, the width of the region's ±3σ band as a fraction of the grey range.
#: On simulated frames the best ball/wall cut of the plain std is near 0.05 (docs/paper.md).
DEFAULT_STD_SCALE = 6.0

_UNLABELLED = -1


def _first_of_frame(mask: np.ndarray, regions: Regions) -> np.ndarray:
    """Keep only the first True of ``mask`` (shape (R,)) in each frame."""
    running = np.cumsum(mask)
    before_frame = running[regions.frame_start[:-1]] - mask[regions.frame_start[:-1]]
    return mask & (running - before_frame[regions.frame] == 1)


def label_regions_threshold(
    regions: Regions,
    threshold1: float = FIGURE_6_7.threshold1,
    threshold2: float = FIGURE_6_7.threshold2,
    std_threshold: float | None = None,
    std_scale: float = DEFAULT_STD_SCALE,
) -> np.ndarray:
    """Label each region by Figure 6, or by Figure 7 where ``std_threshold`` is given.

    Parameters
    ----------
    regions : Regions
        The regions of N frames (R in all).
    threshold1 : float
        Regions with a mean below it are the goal.
    threshold2 : float
        Figure 6, two objects: a region with a mean above it is a wall, else the ball.
    std_threshold : float, optional
        Figure 7, two objects: a region with ``std_scale * std`` above it is the ball, else a
        wall. None applies Figure 6.
    std_scale : float
        Factor from a region's std (pixels on [0, 1]) to the scale of ``std_threshold``.

    Returns
    -------
    numpy.ndarray of int8, shape (R,)
        Label code of each region (WALL, BALL or GOAL).
    """
    mean = regions.mean
    n_objects = np.minimum(regions.n_regions, 3)[regions.frame]  # (R,)
    labels = np.full(mean.shape, _UNLABELLED, dtype=np.int8)

    goal = mean < threshold1
    labels[goal] = Label.GOAL
    two = (n_objects == 2) & ~goal
    if std_threshold is None:
        is_ball = mean <= threshold2
    else:
        is_ball = std_scale * regions.std > std_threshold
    labels[two] = np.where(is_ball[two], Label.BALL, Label.WALL)

    three = (n_objects == 3) & ~goal
    candidate_mean = np.where(three, mean, -np.inf)
    brightest = three & (
        candidate_mean == per_frame(np.maximum, candidate_mean, regions)[regions.frame]
    )
    labels[three] = Label.BALL
    labels[_first_of_frame(brightest, regions)] = Label.WALL

    labels[labels == _UNLABELLED] = Label.WALL

    ball = labels == Label.BALL
    swap = (per_frame(np.add, ball.astype(np.int64), regions) > 1)[regions.frame]
    wall = labels == Label.WALL
    labels[swap & ball] = Label.WALL
    labels[swap & wall] = Label.BALL
    return labels


#: What a threshold on a region's mean is, for the message that refuses one above 1.
_GREY = "a grey level on [0, 1]"


class ThresholdRecogniser(RegionRecogniser):
    """The threshold method without standard deviation (Figure 6).

    Parameters
    ----------
    threshold1 : float
        A region with a mean below it is the goal (the paper's 0.4).
    threshold2 : float
        With two objects, a region with a mean above it is a wall, else the ball (0.7).
    edge_threshold : float
        Least filter-response peak accepted as an edge (see
        :data:`~linescan.perception.edges.DEFAULT_EDGE_THRESHOLD`).
    backend : {"auto", "numba", "python"}
        Whether the kernels run compiled or interpreted (:data:`~linescan.jit.BACKENDS`).
    """

    name = "threshold"

    def __init__(
        self,
        threshold1: float = FIGURE_6_7.threshold1,
        threshold2: float = FIGURE_6_7.threshold2,
        edge_threshold: float = DEFAULT_EDGE_THRESHOLD,
        backend: str = "auto",
    ) -> None:
        super().__init__(edge_threshold=edge_threshold, backend=backend)
        self.threshold1 = threshold1
        self.threshold2 = threshold2
        self.check_params()

    def check_params(self) -> None:
        """Check the edge threshold, backend and Figure 6's two thresholds (0 ≤ t1 ≤ t2 ≤ 1)."""
        super().check_params()
        low = check_number(self.name, "threshold1", self.threshold1, minimum=0.0)
        high = check_number(self.name, "threshold2", self.threshold2, minimum=low)
        if high > 1.0:
            raise InputError(f"{self.name}: threshold2 is {_GREY}; got {self.threshold2!r}")

    def label_regions(self, regions: Regions) -> np.ndarray:
        """Figure 6's label of each region, shape (R,)."""
        return label_regions_threshold(regions, self.threshold1, self.threshold2)


class ThresholdStdRecogniser(RegionRecogniser):
    """The threshold method with standard deviation (Figure 7).

    Parameters
    ----------
    threshold1 : float
        A region with a mean below it is the goal (the paper's 0.4).
    std_threshold : float
        With two objects, a region with ``std_scale * std`` above it is the ball, else a wall
        (Figure 7's "threshold2 = 0.3").
    std_scale : float
        Factor from a region's std (pixels on [0, 1]) to the scale of ``std_threshold``
        (:data:`DEFAULT_STD_SCALE`).
    edge_threshold : float
        Least filter-response peak accepted as an edge.
    backend : {"auto", "numba", "python"}
        Whether the kernels run compiled or interpreted (:data:`~linescan.jit.BACKENDS`).
    """

    name = "threshold-std"

    def __init__(
        self,
        threshold1: float = FIGURE_6_7.threshold1,
        std_threshold: float = FIGURE_6_7.std_threshold,
        std_scale: float = DEFAULT_STD_SCALE,
        edge_threshold: float = DEFAULT_EDGE_THRESHOLD,
        backend: str = "auto",
    ) -> None:
        super().__init__(edge_threshold=edge_threshold, backend=backend)
        self.threshold1 = threshold1
        self.std_threshold = std_threshold
        self.std_scale = std_scale
        self.check_params()

    def check_params(self) -> None:
        """Check the edge threshold, backend, threshold1 (a grey level on [0, 1]) and Figure
        7's std threshold (≥ 0: a scaled spread is never below 0)."""
        super().check_params()
        check_number(
            self.name, "threshold1", self.threshold1, minimum=0.0, maximum=1.0, meaning=_GREY
        )
        check_number(self.name, "std_threshold", self.std_threshold, minimum=0.0)
        check_number(self.name, "std_scale", self.std_scale, minimum=0.0, strict=True)

    def label_regions(self, regions: Regions) -> np.ndarray:
        """Figure 7's label of each region, shape (R,)."""
        return label_regions_threshold(
            regions,
            self.threshold1,
            std_threshold=self.std_threshold,
            std_scale=self.std_scale,
        )
