"""The KheperaSot field's regions and walls: where a point, a disc or a robot may lie.

The playing area is a convex octagon (the rectangle with its four corners cut at 45°); each end
wall has a goal mouth into a box behind it. The scene's *outline* is the octagon and the two
boxes joined at the mouths: everything a robot, its camera or the ball may occupy.
:func:`field_contains` and :func:`goal_box_contains` test points against the parts,
:func:`outline_contains` against the outline, :func:`disc_fits` a disc (a ball's slice, a
robot's body) against every wall segment (:func:`wall_segments`), and :func:`opponent_fits` a
second robot against the first and the ball.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from linescan.world.config import DEFAULT_WORLD, FieldSpec, WorldSpec

__all__ = [
    "disc_fits",
    "field_contains",
    "goal_box_contains",
    "opponent_fits",
    "outline_contains",
    "wall_segments",
]


def opponent_fits(
    xy: np.ndarray,
    robot_pose: np.ndarray,
    ball_xy: np.ndarray,
    world: WorldSpec = DEFAULT_WORLD,
    slack: float = 0.0,
) -> np.ndarray:
    """Whether an opponent centred at ``xy`` stands on the field, clear of the robot and the ball.

    Parameters
    ----------
    xy : numpy.ndarray of float, shape (m, 2)
        Proposed opponent centres.
    robot_pose : numpy.ndarray of float, shape (m, 3)
        The robot carrying the camera, per row.
    ball_xy : numpy.ndarray of float, shape (m, 2)
        The ball per row; a NaN row (no ball) sets no bound.
    world : WorldSpec
        The field, robots and ball.
    slack : float
        Metres kept beyond touching (so that the renderer's own checks pass).

    Returns
    -------
    numpy.ndarray of bool, shape (m,)
    """
    r = world.robot.radius
    fits = field_contains(xy, r + slack, world)
    fits &= np.hypot(*(xy - robot_pose[:, :2]).T) > 2.0 * r + slack
    with np.errstate(invalid="ignore"):  # NaN balls: no ball to stay clear of
        fits &= ~(np.hypot(*(xy - ball_xy).T) <= r + world.ball.radius + slack)
    return fits


def field_contains(
    xy: np.ndarray, clearance: float | np.ndarray = 0.0, world: WorldSpec = DEFAULT_WORLD
) -> np.ndarray:
    """Whether points lie on the playing area at least ``clearance`` from every wall.

    Parameters
    ----------
    xy : array_like of float, shape (..., 2)
        Points on the field frame.
    clearance : float or array_like broadcasting with ``xy[..., 0]``
        Smallest distance to the end, side and corner walls (e.g. a body's radius plus a gap).
    world : WorldSpec
        The field.

    Returns
    -------
    numpy.ndarray of bool, shape (...)
        False also for NaN points. The goal mouths are not part of the playing area.
    """
    pts = np.asarray(xy, dtype=float)
    ax = np.abs(pts[..., 0])
    ay = np.abs(pts[..., 1])
    fld = world.field
    with np.errstate(invalid="ignore"):
        return (
            (ax <= fld.half_length - clearance)
            & (ay <= fld.half_width - clearance)
            & (ax + ay <= fld.diagonal_offset - math.sqrt(2.0) * np.asarray(clearance))
        )


def goal_box_contains(
    xy: np.ndarray, clearance: float | np.ndarray = 0.0, world: WorldSpec = DEFAULT_WORLD
) -> np.ndarray:
    """Whether points lie inside one of the goal boxes, at least ``clearance`` from its walls.

    Parameters
    ----------
    xy : array_like of float, shape (..., 2)
    clearance : float or array_like
        Smallest distance to the box's back and side walls.
    world : WorldSpec

    Returns
    -------
    numpy.ndarray of bool, shape (...)
    """
    pts = np.asarray(xy, dtype=float)
    fld = world.field
    ax = np.abs(pts[..., 0])
    with np.errstate(invalid="ignore"):
        return (
            (ax > fld.half_length)
            & (ax <= fld.half_length + fld.goal_depth - clearance)
            & (np.abs(pts[..., 1]) <= fld.goal_half_width - clearance)
        )


def outline_contains(xy: np.ndarray, world: WorldSpec = DEFAULT_WORLD) -> np.ndarray:
    """Whether points lie inside the scene's outline: on the playing area or in a goal box.

    The outline is the region the rays are cast in (:func:`~linescan.world.rays.cast_rays`):
    a camera or a proximity sensor anywhere inside it sees the walls around it.

    Parameters
    ----------
    xy : array_like of float, shape (..., 2)
    world : WorldSpec

    Returns
    -------
    numpy.ndarray of bool, shape (...)
        False for NaN points; True on the boundary.
    """
    return field_contains(xy, 0.0, world) | goal_box_contains(xy, 0.0, world)


@lru_cache(maxsize=16)
def wall_segments(fld: FieldSpec) -> tuple[np.ndarray, np.ndarray]:
    """Every wall at camera height as a segment: the octagon's edges less the two goal mouths, and
    each goal box's two sides and back.

    Parameters
    ----------
    fld : FieldSpec
        The field.

    Returns
    -------
    start, end : numpy.ndarray of float, shape (S, 2)
        The segments' ends (read-only, cached per field).
    """
    hl, hw, cut = fld.half_length, fld.half_width, fld.corner_cut
    gw, back = fld.goal_half_width, fld.half_length + fld.goal_depth
    segs = [((-hl + cut, sy * hw), (hl - cut, sy * hw)) for sy in (-1.0, 1.0)]
    for sx in (-1.0, 1.0):
        segs += [((sx * hl, -hw + cut), (sx * hl, -gw)), ((sx * hl, gw), (sx * hl, hw - cut))]
        segs += [((sx * hl, sy * gw), (sx * back, sy * gw)) for sy in (-1.0, 1.0)]
        segs += [((sx * back, -gw), (sx * back, gw))]
        segs += [((sx * (hl - cut), sy * hw), (sx * hl, sy * (hw - cut))) for sy in (-1.0, 1.0)]
    start, end = (np.array(part, dtype=float) for part in zip(*segs, strict=True))
    start.flags.writeable = end.flags.writeable = False
    return start, end


def disc_fits(
    xy: np.ndarray, radius: float | np.ndarray, world: WorldSpec = DEFAULT_WORLD
) -> np.ndarray:
    """Whether discs (a ball's slice, a robot's body) lie in the field without crossing a wall.

    The region is the playing area and the two goal boxes, joined at the goal mouths: a disc may
    lie on the playing area, inside a goal box, or across a mouth, as long as it is at least
    ``radius`` from every wall segment (end and side walls, cut corners, the boxes' sides and
    backs; a goal post's edge is the end of a wall).

    Parameters
    ----------
    xy : array_like of float, shape (..., 2)
        Disc centres.
    radius : float or array_like broadcasting with ``xy[..., 0]``
        Disc radius.
    world : WorldSpec

    Returns
    -------
    numpy.ndarray of bool, shape (...)
        False for NaN centres.
    """
    pts = np.asarray(xy, dtype=float)
    rad = np.broadcast_to(np.asarray(radius, dtype=float), pts.shape[:-1])
    # Most discs are clear of the octagon's lines, which needs no segment; the others (near a
    # wall, across a mouth, in a box) are measured against every wall segment.
    fits = np.array(field_contains(pts, rad, world))
    near = ~fits & (field_contains(pts, 0.0, world) | goal_box_contains(pts, 0.0, world))
    if np.any(near):
        start, end = wall_segments(world.field)
        edge = end - start  # (S, 2)
        rel = pts[near][:, np.newaxis, :] - start  # (M, S, 2)
        along = np.clip(np.sum(rel * edge, axis=-1) / np.sum(edge * edge, axis=1), 0.0, 1.0)
        gap = np.hypot(*np.moveaxis(rel - along[..., np.newaxis] * edge, -1, 0)).min(axis=-1)
        fits[near] = gap >= rad[near]
    return fits
