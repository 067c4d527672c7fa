"""Ray casting on the KheperaSot field, vectorised over frames × rays.

The scene seen at the camera's height is two-dimensional: the field is a convex octagon (the
rectangle with its four corners cut at 45°); each end wall has a goal mouth through which a ray
continues into a black box. Rays start anywhere in the scene's outline (the octagon and the two
boxes, :func:`~linescan.world.geometry.outline_contains`), where a robot may drive. The ball is
the circle where the camera's horizontal plane cuts the sphere; an opponent robot is a circle of
the robot's radius. A ray from inside a convex polygon
leaves it through exactly one edge, the one with the smallest exit distance among the edges whose
outward normal makes a positive product with the ray. For a ray there are four such edges: the end
wall and the side wall it heads for, the corner wall between them, and one more corner wall (beside
the end wall when the ray runs more along x than y, beside the side wall otherwise), so each ray
costs four divisions instead of a loop over segments. A ray from inside a goal box meets the box
(its back or a side) or crosses the goal line within the mouth, and from that point of the mouth
goes on across the octagon as any other ray.

:func:`trace` checks a batch of scenes and casts each pixel's centre ray; :func:`cast_rays` is the
caster itself, shared with the renderer (pixels and the blur's guard rays) and the proximity
sensors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from linescan.errors import InputError
from linescan.labels import Label
from linescan.optics import pixel_angles
from linescan.world.camera import camera_position
from linescan.world.config import DEFAULT_WORLD, FieldSpec, WorldSpec
from linescan.world.geometry import outline_contains
from linescan.world.scene import as_rows, first_frame, object_rows

__all__ = ["CHUNK_FRAMES", "Trace", "cast_rays", "trace"]

#: Frames per block when casting: keeps the (frames, rays) temporaries in cache.
CHUNK_FRAMES = 1024

# A ray direction component below this is treated as this (avoids 0 · inf = NaN).
_TINY = 1e-12


@dataclass(frozen=True, eq=False)
class Trace:
    """What the centre ray of each pixel hits first.

    Attributes
    ----------
    labels : numpy.ndarray of int8, shape (N, P)
        :class:`~linescan.labels.Label` code of the surface hit.
    distance : numpy.ndarray of float, shape (N, P)
        Distance from the camera to the hit point, metres.
    cos_incidence : numpy.ndarray of float, shape (N, P)
        Cosine of the angle between the ray and the surface normal at the hit point, in [0, 1]
        (for the ball, the normal of the sphere, which leans up or down by the camera's height
        offset from the ball's centre).
    """

    labels: np.ndarray
    distance: np.ndarray
    cos_incidence: np.ndarray


def _circle_hit(
    cam_x: np.ndarray,
    cam_y: np.ndarray,
    dir_x: np.ndarray,
    dir_y: np.ndarray,
    centre: np.ndarray,
    radius: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Entry distance (inf on a miss) and 2-D cos of incidence of rays on circles, (n, P)."""
    off_x = cam_x - centre[:, 0:1]  # (n, 1)
    off_y = cam_y - centre[:, 1:2]
    along = off_x * dir_x + off_y * dir_y  # (n, P): projection of camera→centre on the ray
    disc = along * along - (off_x * off_x + off_y * off_y - radius * radius)
    with np.errstate(invalid="ignore"):
        root = np.sqrt(disc)  # NaN on a miss and for absent (NaN) circles
        dist = -along - root
        hit = dist > 0.0  # False for NaN
    # At the entry point the circle's normal makes cos α = root / radius with the ray.
    return np.where(hit, dist, np.inf), np.where(hit, root * (1.0 / radius), 0.0)


def _ray_directions(heading: np.ndarray, rel_angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit direction (x, y) of rays at ``heading`` (n, 1) + ``rel_angles`` ((P,) or (n, P))."""
    if rel_angles.ndim == 1:
        # cos(θ + φ) by the addition formula: trigonometry on (n,) and (P,) only.
        cos_h, sin_h = np.cos(heading), np.sin(heading)
        cos_r, sin_r = np.cos(rel_angles), np.sin(rel_angles)
        return cos_h * cos_r - sin_h * sin_r, sin_h * cos_r + cos_h * sin_r
    angle = heading + rel_angles
    return np.cos(angle), np.sin(angle)


def _beside_corner(
    rows: np.ndarray,
    abs_x: np.ndarray,
    abs_y: np.ndarray,
    to_end: np.ndarray,
    to_side: np.ndarray,
    t_corner: np.ndarray,
    cos_corner: np.ndarray,
    fld: FieldSpec,
) -> None:
    """Let the rays of frames ``rows`` leave through the corner wall beside their quadrant's.

    Besides the corner of the quadrant it heads for, a ray runs towards one more corner wall:
    (sign u_x, -sign u_y) when |u_x| > |u_y| (beside the end wall it heads for), else
    (-sign u_x, sign u_y) (beside the side wall). Its exit is
    t = (to_end + (width - to_side) - cut) / (|u_x| - |u_y|), resp.
    t = ((length - to_end) + to_side - cut) / (|u_y| - |u_x|), and cos α = ||u_x| - |u_y|| / √2.
    The wall beside the end wall lies where sign(u_y)·y ≤ -(width/2 - cut), and sign(u_y)·y only
    grows along the ray, so only a camera already there (|c_y| ≥ width/2 - cut) can meet it;
    likewise |c_x| ≥ length/2 - cut for the wall beside the side wall. The caller passes the
    frames of such cameras only; ``t_corner`` and ``cos_corner`` are updated in place where the
    neighbour is nearer.
    """
    diff = abs_x[rows] - abs_y[rows]
    ahead = to_end[rows] - to_side[rows]
    t_beside = np.where(diff > 0.0, ahead + fld.width, fld.length - ahead) - fld.corner_cut
    np.abs(diff, out=diff)
    t_beside /= np.maximum(diff, _TINY)
    nearer = t_beside < t_corner[rows]
    t_corner[rows] = np.where(nearer, t_beside, t_corner[rows])
    cos_corner[rows] = np.where(nearer, diff * (1.0 / math.sqrt(2.0)), cos_corner[rows])


def _octagon_walls(
    cam_x: np.ndarray, cam_y: np.ndarray, dir_x: np.ndarray, dir_y: np.ndarray, fld: FieldSpec
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The wall or goal that rays from points of the (closed) octagon meet: the exact caster.

    ``cam_x``, ``cam_y`` are (n, 1), ``dir_x``, ``dir_y`` (n, P). A ray leaving through a goal
    mouth goes on into the box behind it, whose back or side it then meets. Returns distance,
    label and cos of incidence, (n, P).
    """
    right = dir_x >= 0.0
    up = dir_y >= 0.0
    # |u| kept away from 0 so that exit distances stay finite (cos α changes by < 1e-12).
    abs_x = np.maximum(np.abs(dir_x), _TINY)
    abs_y = np.maximum(np.abs(dir_y), _TINY)

    # Exit through the end wall (x = ±L/2) or side wall (y = ±W/2) the ray heads for:
    # t = (L/2 - sign(u_x)·c_x) / |u_x|.
    to_end = np.where(right, fld.half_length - cam_x, fld.half_length + cam_x)
    to_side = np.where(up, fld.half_width - cam_y, fld.half_width + cam_y)
    t_end = to_end / abs_x
    t_side = to_side / abs_y
    # The corner wall s_x·x + s_y·y = D (s = ±1) has normal (s_x, s_y)/√2, and the ray can leave
    # through it when s_x·u_x + s_y·u_y > 0; then t = (D - s_x·c_x - s_y·c_y) / (s_x·u_x + s_y·u_y).
    # That holds for the corner of the quadrant the ray heads for, (sign u_x, sign u_y), and for
    # one neighbour (see _beside_corner).
    abs_sum = abs_x + abs_y
    t_corner = (to_end + to_side - fld.corner_cut) / abs_sum
    cos_corner = abs_sum * (1.0 / math.sqrt(2.0))
    # The neighbour can only be met from a camera beyond the inner end of a corner wall.
    zone = np.flatnonzero(
        (np.abs(cam_x[:, 0]) >= fld.half_length - fld.corner_cut)
        | (np.abs(cam_y[:, 0]) >= fld.half_width - fld.corner_cut)
    )
    if zone.size:
        _beside_corner(zone, abs_x, abs_y, to_end, to_side, t_corner, cos_corner, fld)
    hits_corner = t_corner < t_side
    t_other = np.minimum(t_side, t_corner)
    hits_end = t_end <= t_other
    dist = np.minimum(t_end, t_other)
    cos_inc = np.where(hits_corner, cos_corner, abs_y)
    np.copyto(cos_inc, abs_x, where=hits_end)

    # Through a goal mouth: on into the box, whose back (x = ±(L/2 + depth)) or side
    # (y = ±goal_width/2) the ray then meets.
    mouth = hits_end & (np.abs(cam_y + t_end * dir_y) <= fld.goal_half_width)
    labels = np.zeros(dist.shape, dtype=np.int8)  # Label.WALL
    if mouth.any():
        t_back = (to_end + fld.goal_depth) / abs_x
        t_post = np.where(up, fld.goal_half_width - cam_y, fld.goal_half_width + cam_y) / abs_y
        hits_post = t_post < t_back
        np.copyto(dist, np.minimum(t_back, t_post), where=mouth)
        np.copyto(cos_inc, np.where(hits_post, abs_y, abs_x), where=mouth)
        labels[mouth] = Label.GOAL
    return dist, labels, cos_inc


def _box_walls(
    cam_x: np.ndarray, cam_y: np.ndarray, dir_x: np.ndarray, dir_y: np.ndarray, fld: FieldSpec
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """As :func:`_octagon_walls` for points inside a goal box (|x| > L/2, |y| ≤ goal_width/2).

    A ray from inside a box meets the box's back or one of its sides (the goal), or leaves
    through the mouth: a ray that reaches the goal line x = ±L/2 within the mouth has not met a
    side before it, and goes on from that point of the mouth across the octagon
    (:func:`_octagon_walls`, one ray per point).
    """
    side = np.sign(cam_x)  # (m, 1): +1 in the box at +x
    abs_x = np.maximum(np.abs(dir_x), _TINY)
    abs_y = np.maximum(np.abs(dir_y), _TINY)
    deeper = side * dir_x > 0.0
    # Along x: to the back wall for rays heading deeper, else to the goal line.
    depth = np.abs(cam_x)
    t_x = np.where(deeper, fld.half_length + fld.goal_depth - depth, depth - fld.half_length)
    t_x /= abs_x
    gw = fld.goal_half_width
    t_post = np.where(dir_y >= 0.0, gw - cam_y, gw + cam_y) / abs_y
    hits_side = t_post < t_x
    dist = np.minimum(t_x, t_post)
    cos_inc = np.where(hits_side, abs_y, abs_x)
    labels = np.full(dist.shape, Label.GOAL, dtype=np.int8)
    out = ~deeper & ~hits_side
    if out.any():
        rows, cols = np.nonzero(out)
        t_in = t_x[rows, cols]
        ux, uy = dir_x[rows, cols], dir_y[rows, cols]
        # The entry point, on the goal line itself (not a rounding error outside the octagon).
        entry_x = (side[rows, 0] * fld.half_length)[:, np.newaxis]
        entry_y = np.clip(cam_y[rows, 0] + t_in * uy, -gw, gw)[:, np.newaxis]
        d_on, lab_on, cos_on = _octagon_walls(
            entry_x, entry_y, ux[:, np.newaxis], uy[:, np.newaxis], fld
        )
        dist[rows, cols] = t_in + d_on[:, 0]
        labels[rows, cols] = lab_on[:, 0]
        cos_inc[rows, cols] = cos_on[:, 0]
    return dist, labels, cos_inc


def _wall_hits(
    cam_xy: np.ndarray, dir_x: np.ndarray, dir_y: np.ndarray, fld: FieldSpec
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distance, label and cos of incidence (n, P) of the wall or goal each ray meets first."""
    cam_x = cam_xy[:, 0:1]
    cam_y = cam_xy[:, 1:2]
    in_box = np.abs(cam_x[:, 0]) > fld.half_length
    if not in_box.any():
        return _octagon_walls(cam_x, cam_y, dir_x, dir_y, fld)
    dist = np.empty(dir_x.shape)
    labels = np.empty(dir_x.shape, dtype=np.int8)
    cos_inc = np.empty(dir_x.shape)
    for rows, caster in ((~in_box, _octagon_walls), (in_box, _box_walls)):
        if rows.any():
            dist[rows], labels[rows], cos_inc[rows] = caster(
                cam_x[rows], cam_y[rows], dir_x[rows], dir_y[rows], fld
            )
    return dist, labels, cos_inc


def cast_rays(
    cam_xy: np.ndarray,
    heading: np.ndarray,
    rel_angles: np.ndarray,
    ball_xy: np.ndarray | None,
    opponent_xy: np.ndarray | None,
    world: WorldSpec,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What rays from points of the scene's outline hit first: the exact caster, unchecked.

    Parameters
    ----------
    cam_xy : numpy.ndarray of float, shape (n, 2)
        Where the rays start: on the playing area or inside a goal box
        (:func:`~linescan.world.geometry.outline_contains`; not checked).
    heading : numpy.ndarray of float, shape (n, 1)
        Direction the ray angles are measured from, radians.
    rel_angles : numpy.ndarray of float, shape (P,) or (n, P)
        Ray directions relative to ``heading``, counter-clockwise positive.
    ball_xy, opponent_xy : numpy.ndarray of float, shape (n, 2), or None
        The ball's and an opponent robot's centre per row; NaN rows (or None) where absent.
    world : WorldSpec
        The field, the ball's slice at the camera's height and the robot's radius.

    Returns
    -------
    distance : numpy.ndarray of float, shape (n, P)
        Metres to the first surface.
    labels : numpy.ndarray of int8, shape (n, P)
        :class:`~linescan.labels.Label` code of that surface.
    cos_incidence : numpy.ndarray of float, shape (n, P)
        Cosine of the angle between the ray and the surface's normal.
    """
    cam_x = cam_xy[:, 0:1]
    cam_y = cam_xy[:, 1:2]
    dir_x, dir_y = _ray_directions(heading, rel_angles)
    dist, labels, cos_inc = _wall_hits(cam_xy, dir_x, dir_y, world.field)

    if _present(ball_xy):
        t_ball, cos_ball = _circle_hit(cam_x, cam_y, dir_x, dir_y, ball_xy, world.ball_slice_radius)
        # The sphere's normal at the hit leans by the camera's height offset from the centre;
        # its horizontal part is the slice circle's normal scaled by slice_radius / radius.
        cos_ball *= world.ball_slice_radius / world.ball.radius
        nearer = t_ball < dist
        np.copyto(dist, t_ball, where=nearer)
        np.copyto(cos_inc, cos_ball, where=nearer)
        labels[nearer] = Label.BALL
    if _present(opponent_xy):
        t_robot, cos_robot = _circle_hit(
            cam_x, cam_y, dir_x, dir_y, opponent_xy, world.robot.radius
        )
        nearer = t_robot < dist
        np.copyto(dist, t_robot, where=nearer)
        np.copyto(cos_inc, cos_robot, where=nearer)
        labels[nearer] = Label.ROBOT
    return dist, labels, cos_inc


def _present(xy: np.ndarray | None) -> bool:
    """Whether any row of ``xy`` holds an object (casting against nothing is skipped)."""
    return xy is not None and not np.all(np.isnan(xy[:, 0]))


def trace(
    robot_pose: np.ndarray,
    ball_xy: np.ndarray | None = None,
    opponent_pose: np.ndarray | None = None,
    world: WorldSpec = DEFAULT_WORLD,
    angles: np.ndarray | None = None,
) -> Trace:
    """What each pixel's centre ray hits: geometry only, no shading or noise (cheap).

    Parameters
    ----------
    robot_pose : array_like of float, shape (N, 3) or (3,)
        ``(x, y, θ)`` of the robot carrying the camera. The camera must be inside the scene's
        outline: on the playing area or in a goal box.
    ball_xy : array_like of float, shape (N, 2) or (2,), optional
        Ball centre per frame; a row of NaN (or None for all frames) means no ball.
    opponent_pose : array_like of float, shape (N, 3) or (3,), optional
        Opponent robot per frame; a row of NaN (or None) means none.
    world : WorldSpec
        The scene's numbers.
    angles : array_like of float, shape (P,) or (N, P), optional
        Ray angles relative to the heading (counter-clockwise positive); default the camera's
        pixel angles (:func:`~linescan.optics.pixel_angles`), P = ``world.camera.n_pixels``.

    Returns
    -------
    Trace
        ``labels``, ``distance`` and ``cos_incidence``, each of shape (N, P).

    Raises
    ------
    InputError
        On arrays of the wrong shape, frame counts that disagree, non-finite poses, a camera
        outside the field and its goal boxes, ball or opponent rows holding infinity or mixing
        numbers and NaN.
    """
    pose = as_rows(robot_pose, 3, "robot_pose")
    n = pose.shape[0]
    if not np.all(np.isfinite(pose)):
        raise InputError(f"robot_pose must be finite (frame {first_frame(~np.isfinite(pose))})")
    cam = camera_position(pose, world)
    inside = outline_contains(cam, world)
    if not np.all(inside):
        i = first_frame(~inside)
        raise InputError(
            f"robot_pose of frame {i} puts the camera at ({cam[i, 0]:.4g}, {cam[i, 1]:.4g}),"
            " outside the field and its goal boxes"
        )
    ball = None if ball_xy is None else object_rows(ball_xy, 2, "ball_xy", n)
    opponent = None if opponent_pose is None else object_rows(opponent_pose, 3, "opponent_pose", n)
    rel = pixel_angles(world.camera) if angles is None else np.asarray(angles, dtype=float)
    if rel.ndim == 1:
        rel = rel[np.newaxis, :]
    if rel.ndim != 2 or rel.shape[0] not in (1, n):
        raise InputError(f"angles must have shape (P,) or ({n}, P); got {rel.shape}")
    n_rays = rel.shape[1]
    distance = np.empty((n, n_rays))
    labels = np.empty((n, n_rays), dtype=np.int8)
    cos_inc = np.empty((n, n_rays))
    for start in range(0, n, CHUNK_FRAMES):
        part = slice(start, min(start + CHUNK_FRAMES, n))
        rel_part = rel[0] if rel.shape[0] == 1 else rel[part]
        d, lab, c = cast_rays(
            cam[part],
            pose[part, 2:3],
            rel_part,
            None if ball is None else ball[part],
            None if opponent is None else opponent[part, :2],
            world,
        )
        distance[part], labels[part], cos_inc[part] = d, lab, c
    return Trace(labels=labels, distance=distance, cos_incidence=cos_inc)
