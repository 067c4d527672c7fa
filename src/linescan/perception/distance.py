"""The ball's distance from the apparent width of its extent in the line image.

The camera looks horizontally at height ``camera_height``, so its rays cut the ball (a sphere of
diameter ``ball_diameter`` whose centre is ``ball_centre_height`` above the floor) in a circle of
radius ``r = √(R² − (camera_height − ball_centre_height)²)`` (0.0322 m on the K213 robot), not
in its full diameter. A circle of radius ``r`` whose centre is ``d`` away subtends ``2·asin(r/d)``
whatever its bearing, so a ball seen over the angle ``w`` is ``d = r / sin(w/2)`` away.

The angle comes from the pinhole map (:mod:`linescan.optics`): the ball's pixels ``first..last``
span from the left edge of pixel ``first`` to the right edge of pixel ``last``. A pixel is the
ball's when its centre ray hits the ball, so each true edge lies within half a pixel of that
boundary, and the boundary is the middle of where it can be.

A ball cut by the image border (its extent touches pixel 0 or the last pixel) shows only part of
its width: the width seen is a lower bound, so ``r / sin(w/2)`` is an upper bound of the
distance. The estimator refuses the distance of such a ball (NaN) and keeps the bound; the
distance class is still told where the bound alone settles it (a bound below the near class's
limit means near). The ball's brightness does not stand in: it depends as much on the light's
fall-off, the exposure and the ball's own tone, which differ between fields, as on its distance
(``docs/distance.md`` gives the figures).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np

from linescan.cameras import K213, LineCameraSpec
from linescan.errors import InputError
from linescan.labels import POSITION_WORDS, DistanceClass, PositionWords
from linescan.optics import pixel_edges
from linescan.representations.percept import Percept
from linescan.validation import as_count, as_number

__all__ = [
    "DEFAULT_BALL_DISTANCE",
    "BallDistance",
    "BallDistanceSpec",
    "attach_ball_distance",
    "estimate_ball_distance",
]


@dataclass(frozen=True)
class BallDistanceSpec:
    """What the estimator knows of the ball and the camera (nominal numbers, not the world's).

    Attributes
    ----------
    ball_diameter : float
        The ball's diameter, metres (a tennis ball: 0.066 m, FIRA KheperaSot Law 1).
    ball_centre_height : float
        Height of the ball's centre above the floor (it rests on the floor: half the diameter).
    camera_height : float
        Height of the camera's optical axis above the floor (0.040 m on the K213 turret).
    n_pixels : int
        Pixels of the line camera.
    fov : float
        Horizontal field of view, radians (36° on the K213).
    words : PositionWords
        Where near ends and far starts.

    Raises
    ------
    InputError
        On a non-positive size, a camera height outside the ball (the rays would miss it), or a
        field of view outside (0, π).
    """

    ball_diameter: float = 0.066
    ball_centre_height: float = 0.033
    camera_height: float = 0.040
    n_pixels: int = K213.n_pixels
    fov: float = K213.fov
    words: PositionWords = field(default=POSITION_WORDS)

    def __post_init__(self) -> None:
        as_number(self.ball_diameter, "ball_diameter", minimum=0.0, strict=True)
        as_number(self.ball_centre_height, "ball_centre_height")
        as_number(self.camera_height, "camera_height")
        if as_count(self.n_pixels, "n_pixels") < 1:
            raise InputError(f"n_pixels must be at least 1; got {self.n_pixels}")
        fov = as_number(self.fov, "fov", minimum=0.0, strict=True)
        if not fov < math.pi:
            raise InputError(f"fov must lie in (0, π) radians; got {fov:g}")
        if not abs(self.camera_height - self.ball_centre_height) < self.ball_diameter / 2.0:
            raise InputError(
                f"the camera's height ({self.camera_height:g} m) must lie within the ball's"
                f" ({self.ball_centre_height:g} ± {self.ball_diameter / 2.0:g} m), or its rays"
                " miss the ball"
            )

    def for_camera(self, camera: LineCameraSpec) -> BallDistanceSpec:
        """The same ball and camera height, read through ``camera``'s pixels."""
        if (camera.n_pixels, camera.fov) == (self.n_pixels, self.fov):
            return self
        return replace(self, n_pixels=camera.n_pixels, fov=camera.fov)

    @property
    def slice_radius(self) -> float:
        """Radius of the ball's circle at the camera's height, metres (≈ 0.0322 on the K213)."""
        dz = self.camera_height - self.ball_centre_height
        return math.sqrt((self.ball_diameter / 2.0) ** 2 - dz**2)


DEFAULT_BALL_DISTANCE = BallDistanceSpec()

# Plain ints of the class codes: an IntEnum costs a lookup each time numpy converts it.
_NEAR, _UNKNOWN = int(DistanceClass.NEAR), int(DistanceClass.UNKNOWN)


@dataclass(frozen=True, eq=False)
class BallDistance:
    """Distances of the balls of N frames.

    Attributes
    ----------
    distance : numpy.ndarray of float, shape (N,)
        Camera to ball centre, metres; NaN where no ball is seen or it is cut by the border.
    upper_bound : numpy.ndarray of float, shape (N,)
        A distance the ball is no further than: ``distance`` for a whole ball, the bound from
        the visible width for a cut one, NaN where no ball is seen.
    cut : numpy.ndarray of bool, shape (N,)
        Whether the extent touches the image border (its width is then a lower bound).
    distance_class : numpy.ndarray of int8, shape (N,)
        :class:`~linescan.labels.DistanceClass` of ``distance``; for a cut ball NEAR when the
        bound is below the near limit, else UNKNOWN.
    """

    distance: np.ndarray
    upper_bound: np.ndarray
    cut: np.ndarray
    distance_class: np.ndarray


def _as_extent(extent: object, n_pixels: int) -> np.ndarray:
    arr = np.asarray(extent)
    if arr.ndim == 1:
        arr = arr[np.newaxis]
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InputError(f"ball_extent must have shape (N, 2) or (2,); got {np.shape(extent)}")
    if arr.dtype.kind not in "iu":
        raise InputError(f"ball_extent must be integers; got dtype {arr.dtype}")
    first, last = arr[:, 0], arr[:, 1]
    # a valid row is (-1, -1) or 0 <= first <= last < n_pixels
    bad = np.where(first == -1, last != -1, (first < 0) | (first > last) | (last >= n_pixels))
    if bad.any():
        row = int(np.argmax(bad))
        raise InputError(
            f"ball_extent {arr[row].tolist()} of frame {row} is neither (-1, -1) nor"
            f" 0 <= first <= last <= {n_pixels - 1}"
        )
    return arr


@lru_cache(maxsize=16)
def _edges(spec: BallDistanceSpec) -> np.ndarray:
    edges = pixel_edges(spec)  # (n_pixels + 1,), decreasing from left to right
    edges.flags.writeable = False
    return edges


def estimate_ball_distance(
    ball_extent: object, spec: BallDistanceSpec = DEFAULT_BALL_DISTANCE
) -> BallDistance:
    """The ball's distance from the width of its pixel extent.

    Parameters
    ----------
    ball_extent : array_like of int, shape (N, 2) or (2,)
        First and last ball pixel per frame, ``(-1, -1)`` where no ball is seen.
    spec : BallDistanceSpec
        The ball and the camera.

    Returns
    -------
    BallDistance
        Arrays of shape (N,).

    Raises
    ------
    InputError
        On an extent of the wrong shape or dtype, or one that is neither ``(-1, -1)`` nor
        ``0 <= first <= last < n_pixels``.
    """
    extent = _as_extent(ball_extent, spec.n_pixels)
    first, last = extent[:, 0], extent[:, 1]
    unseen = first < 0
    cut = (first == 0) | (last == spec.n_pixels - 1)
    # unseen rows (-1, -1) read edges[-1] - edges[0] < 0: a finite number, set to NaN below
    width = _edges(spec)[first] - _edges(spec)[last + 1]
    bound = spec.slice_radius / np.sin(0.5 * width)
    bound[unseen] = np.nan
    distance = bound.copy()
    distance[cut] = np.nan
    words = spec.words
    # NaN sorts last, so it reads FAR here; unseen and cut rows are overwritten below
    cls = np.searchsorted(np.array([words.near_below, words.far_from]), distance, side="right")
    cls = cls.astype(np.int8)
    told_near = cut & (bound < words.near_below)
    cls[unseen | cut] = _UNKNOWN
    cls[told_near] = _NEAR
    return BallDistance(distance, bound, cut, cls)


def attach_ball_distance(
    percept: Percept, spec: BallDistanceSpec = DEFAULT_BALL_DISTANCE
) -> Percept:
    """The percept with the ball's distance (and its class, unless it has one) from its extent.

    Percepts without a ball extent (the neural network's) are returned as they are; so are
    percepts that already carry a distance.
    """
    if percept.ball_extent is None or percept.ball_distance is not None:
        return percept
    found = estimate_ball_distance(percept.ball_extent, spec)
    cls = found.distance_class if percept.distance_class is None else percept.distance_class
    return replace(percept, ball_distance=found.distance, distance_class=cls)
