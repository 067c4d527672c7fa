"""What a recogniser provides: the :class:`Percept` of a batch of frames."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from linescan.cameras import K213, LineCameraSpec
from linescan.labels import POSITION_WORDS, Label, image_third, label_runs_extent

__all__ = ["Percept"]


def _centre(extent: np.ndarray) -> np.ndarray:
    centre = extent.sum(axis=1) / 2.0
    return np.where(extent[:, 0] < 0, np.nan, centre)


@dataclass(frozen=True, eq=False)
class Percept:
    """A recogniser's answer for a batch of N frames.

    Attributes
    ----------
    ball_seen : numpy.ndarray of bool, shape (N,)
        Whether the ball is in view.
    ball_centre : numpy.ndarray of float, shape (N,)
        Centre pixel of the ball, ``(first + last) / 2`` of its extent; NaN when not seen.
    ball_extent : numpy.ndarray of int, shape (N, 2) or None
        First and last ball pixel, ``(-1, -1)`` when not seen; None for methods that give only a
        centre (the neural network).
    goal_seen : numpy.ndarray of bool, shape (N,) or None
        Whether the goal is in view; None for methods that do not say.
    goal_extent : numpy.ndarray of int, shape (N, 2) or None
        First and last goal pixel, ``(-1, -1)`` when not seen.
    labels : numpy.ndarray of int8, shape (N, n_pixels) or None
        Per-pixel labels, for methods that label pixels.
    distance_class : numpy.ndarray of int8, shape (N,) or None
        :class:`~linescan.labels.DistanceClass` of the ball, for methods that estimate it.
    robot_extent : numpy.ndarray of int, shape (N, 2) or None
        First and last pixel of an opponent robot, ``(-1, -1)`` when none is seen; None for
        methods that do not label robots' pixels.
    ball_distance : numpy.ndarray of float, shape (N,) or None
        Camera-to-ball-centre distance in metres, NaN where the ball is not seen or its
        distance cannot be told (see :mod:`linescan.perception.distance`); None for methods
        that give no ball extent.
    camera : LineCameraSpec
        The camera whose pixels the centres, extents and labels count (``labels`` has its
        ``n_pixels`` columns); :meth:`~linescan.perception.base.Recogniser.predict` sets it.
    """

    ball_seen: np.ndarray
    ball_centre: np.ndarray
    ball_extent: np.ndarray | None = None
    goal_seen: np.ndarray | None = None
    goal_extent: np.ndarray | None = None
    labels: np.ndarray | None = None
    distance_class: np.ndarray | None = None
    robot_extent: np.ndarray | None = None
    ball_distance: np.ndarray | None = None
    camera: LineCameraSpec = K213

    def __len__(self) -> int:
        return int(self.ball_seen.shape[0])

    @property
    def ball_third(self) -> np.ndarray:
        """Image third of the ball (:class:`~linescan.labels.Third` codes), shape (N,).

        The thirds are those of :attr:`camera`'s image.
        """
        return image_third(self.ball_centre, replace(POSITION_WORDS, n_pixels=self.camera.n_pixels))

    @property
    def robot_seen(self) -> np.ndarray | None:
        """Whether an opponent robot is in view, shape (N,); None without ``robot_extent``."""
        return None if self.robot_extent is None else self.robot_extent[:, 0] >= 0

    @classmethod
    def from_labels(
        cls,
        labels: np.ndarray,
        distance_class: np.ndarray | None = None,
        camera: LineCameraSpec = K213,
    ) -> Percept:
        """Build the percept of per-pixel labels.

        The ball, the goal and a robot are each the widest contiguous run of their label (a
        recogniser that leaves two ball regions is judged by the wider one).

        Parameters
        ----------
        labels : numpy.ndarray of int, shape (N, n_pixels)
            Per-pixel label codes.
        distance_class : numpy.ndarray of int8, shape (N,), optional
            A distance class estimate to carry along.
        camera : LineCameraSpec
            The camera of the labels' pixels (default the K213).
        """
        labels = np.asarray(labels, dtype=np.int8)
        ball_extent = label_runs_extent(labels, Label.BALL)
        goal_extent = label_runs_extent(labels, Label.GOAL)
        robot_extent = label_runs_extent(labels, Label.ROBOT)
        return cls(
            ball_seen=ball_extent[:, 0] >= 0,
            ball_centre=_centre(ball_extent),
            ball_extent=ball_extent,
            goal_seen=goal_extent[:, 0] >= 0,
            goal_extent=goal_extent,
            labels=labels,
            distance_class=distance_class,
            robot_extent=robot_extent,
            camera=camera,
        )
