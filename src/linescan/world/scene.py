"""The scene a caller hands in, checked: per-frame rows of poses and objects, drawable bodies.

:func:`as_rows` and :func:`object_rows` are the one meaning of a per-frame array of poses or of
an optional object (a row of NaN: none in that frame); :func:`check_frames` checks what
:func:`~linescan.world.render.render` is given (every body in the field or its goal boxes, none
overlapping, the turn within the blur's bound), and :func:`clamp_to_contact` moves a physics
solver's state, whose bodies touch a hair inside one another, back to contact so that it may be
drawn.
"""

from __future__ import annotations

import math

import numpy as np

from linescan.errors import InputError
from linescan.world.config import DEFAULT_WORLD, WorldSpec
from linescan.world.geometry import disc_fits

__all__ = ["as_rows", "check_frames", "clamp_to_contact", "first_frame", "object_rows"]

# Rounds of pushing two overlapping robots apart and back into the outline (clamp_to_contact).
_CLAMP_ROUNDS = 8

# Slack for "touching" in the input checks (metres), so that sampled poses at exactly the
# clearance pass.
_TOUCH = 1e-9


def as_rows(
    value: object,
    width: int,
    name: str,
    n_frames: int | None = None,
    against: str = "robot_pose has {n}",
) -> np.ndarray:
    """A per-frame array of rows, checked: (N, width) floats; one row (width,) is a batch of one.

    Parameters
    ----------
    value : array_like of float, shape (N, width) or (width,)
        What was given.
    width : int
        Numbers in a row (3 for a pose, 2 for a point).
    name : str
        What to call it in a message.
    n_frames : int, optional
        The frames the other arrays set: a single row broadcasts to that many, other row counts
        are refused, saying what set ``n_frames`` (``against``, formatted with ``n``).
    against : str
        What set ``n_frames``, for the message.

    Returns
    -------
    numpy.ndarray of float, shape (N, width)
        ``value`` itself where it already is one (a read-only broadcast view for a single row).

    Raises
    ------
    InputError
        On values that are not numbers, a wrong shape or a row count that disagrees.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be numbers; got {value!r:.60}") from exc
    if arr.ndim == 1:
        arr = arr[np.newaxis, :]
    if arr.ndim != 2 or arr.shape[1] != width:
        raise InputError(f"{name} must have shape ({width},) or (N, {width}); got {arr.shape}")
    if n_frames is not None and arr.shape[0] != n_frames:
        if arr.shape[0] == 1:
            arr = np.broadcast_to(arr, (n_frames, width))
        else:
            raise InputError(f"{name} has {arr.shape[0]} rows but {against.format(n=n_frames)}")
    return arr


def object_rows(value: object, width: int, name: str, n_frames: int) -> np.ndarray:
    """An optional object per frame (a ball, an opponent), checked: rows all finite or all NaN.

    Parameters
    ----------
    value : array_like of float, shape (n_frames, width) or (width,), or None
        The object's row per frame; a row of NaN means none in that frame, and None none in any.
    width : int
        Numbers in a row.
    name : str
        What to call it in a message.
    n_frames : int
        Frames of the batch (a single row broadcasts).

    Returns
    -------
    numpy.ndarray of float, shape (n_frames, width)
        A copy. Infinity is refused outright: it is neither a place nor "absent".

    Raises
    ------
    InputError
        As :func:`as_rows`, and on a row holding infinity or mixing numbers and NaN.
    """
    if value is None:
        return np.full((n_frames, width), np.nan)
    arr = np.array(as_rows(value, width, name, n_frames), dtype=float)
    if np.any(np.isinf(arr)):
        raise InputError(
            f"{name} of frame {first_frame(np.isinf(arr))} holds infinity;"
            " a row is either all finite numbers or all NaN (absent)"
        )
    nan = np.isnan(arr)
    mixed = nan.any(axis=1) & ~nan.all(axis=1)
    if np.any(mixed):
        raise InputError(
            f"{name} of frame {first_frame(mixed)} mixes numbers and NaN;"
            " a row is either all numbers or all NaN (absent)"
        )
    return arr


def first_frame(mask: np.ndarray) -> int:
    """The first frame (index along axis 0) where ``mask`` holds a True, for a message.

    Parameters
    ----------
    mask : array_like of bool, shape (N, ...)

    Returns
    -------
    int
        0 when no entry is True.
    """
    mask = np.asarray(mask)
    return int(np.argmax(mask.reshape(mask.shape[0], -1).any(axis=1)))


def _into_field(xy: np.ndarray, radius: float, world: WorldSpec) -> np.ndarray:
    """Nearest points (n, 2) at which a disc of ``radius`` lies on the playing area."""
    fld = world.field
    half = np.array([fld.half_length - radius, fld.half_width - radius])
    out = np.clip(xy, -half, half)
    # The corner walls |x| + |y| = D: move back along their normal, then onto the end points.
    excess = np.abs(out).sum(axis=1) - (fld.diagonal_offset - math.sqrt(2.0) * radius)
    over = excess > 0.0
    if np.any(over):
        out[over] -= np.sign(out[over]) * (excess[over, np.newaxis] / 2.0)
        out[over] = np.clip(out[over], -half, half)
    return out


def _into_outline(xy: np.ndarray, radius: float, world: WorldSpec) -> np.ndarray:
    """Points (n, 2) at which a disc of ``radius`` lies in the outline, near ``xy``.

    A disc that fits already stays. Any other goes to the nearest of three places that fit:
    on the playing area (:func:`_into_field`), in the channel of the goal mouth on its side
    (``|y| ≤ goal_width/2 - radius``, from ``radius`` before the goal line to ``radius`` before
    the box's back), or straight away from the nearer goal post to touching it.
    """
    out = np.array(xy, dtype=float)
    stray = ~disc_fits(out, radius, world)
    if not np.any(stray):
        return out
    fld = world.field
    pts = out[stray]
    side = np.where(pts[:, 0] >= 0.0, 1.0, -1.0)
    back = fld.half_length + fld.goal_depth - radius
    channel = np.column_stack(
        [
            side * np.clip(np.abs(pts[:, 0]), fld.half_length - radius, back),
            np.clip(pts[:, 1], radius - fld.goal_half_width, fld.goal_half_width - radius),
        ]
    )
    post = np.column_stack(
        [side * fld.half_length, np.where(pts[:, 1] >= 0.0, 1.0, -1.0) * fld.goal_half_width]
    )
    away = pts - post
    reach = np.hypot(away[:, 0], away[:, 1])
    # A centre on the post itself has no direction: out of the box, along -x.
    away = np.where(reach[:, np.newaxis] > 0.0, away, np.column_stack([-side, 0.0 * side]))
    by_post = post + away * (radius / np.maximum(reach, np.finfo(float).tiny))[:, np.newaxis]
    candidates = np.stack([_into_field(pts, radius, world), channel, by_post])  # (3, m, 2)
    moved = np.hypot(*(candidates - pts).transpose(2, 0, 1))  # (3, m)
    # (The playing area's point always fits; argmin takes it, the first, should none.)
    moved[~disc_fits(candidates, radius - _TOUCH, world)] = np.inf
    out[stray] = candidates[np.argmin(moved, axis=0), np.arange(pts.shape[0])]
    return out


def _apart(xy: np.ndarray, centre: np.ndarray, gap: float) -> np.ndarray:
    """``xy`` (n, 2) moved straight away from ``centre`` (n, 2) to at least ``gap``, NaN kept."""
    offset = xy - centre
    dist = np.hypot(offset[:, 0], offset[:, 1])
    with np.errstate(invalid="ignore"):
        close = dist < gap
    if not np.any(close):
        return xy
    out = xy.copy()
    # Coincident centres have no direction: push along +x.
    direction = np.where(
        dist[close, np.newaxis] > 0.0,
        offset[close] / np.maximum(dist[close, np.newaxis], np.finfo(float).tiny),
        [1.0, 0.0],
    )
    out[close] = centre[close] + gap * direction
    return out


def clamp_to_contact(
    robot_pose: np.ndarray,
    ball_xy: np.ndarray,
    opponent_pose: np.ndarray,
    world: WorldSpec = DEFAULT_WORLD,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Move bodies that a physics solver left a hair inside one another back to contact.

    Rigid-body solvers let touching bodies overlap by their slop; the renderer's checks refuse
    that. For rendering only: each robot's body that crosses a wall is moved back into the
    outline (the playing area, the goal box or the mouth between them, whichever is nearest),
    two overlapping robots are moved apart symmetrically to touching, and the ball is
    moved straight away from each robot it overlaps to touching. A ball pinned between a robot
    and a wall may then overlap the wall by the slop, which the ray caster draws as it is, and
    two robots squeezed into a corner are left closer than touching by what eight rounds of
    pushing apart leave (the caster draws that too).

    Parameters
    ----------
    robot_pose : numpy.ndarray of float, shape (N, 3)
    ball_xy : numpy.ndarray of float, shape (N, 2)
        NaN rows: no ball.
    opponent_pose : numpy.ndarray of float, shape (N, 3)
        NaN rows: no opponent.
    world : WorldSpec

    Returns
    -------
    robot_pose, ball_xy, opponent_pose : numpy.ndarray
        Copies, moved where needed; headings unchanged.
    """
    radius = world.robot.radius
    pose = np.array(robot_pose, dtype=float)
    ball = np.array(ball_xy, dtype=float)
    opponent = np.array(opponent_pose, dtype=float)
    pose[:, :2] = _into_outline(pose[:, :2], radius, world)
    has_opp = np.isfinite(opponent[:, 0])
    if np.any(has_opp):
        opp = opponent[has_opp, :2]
        own = pose[has_opp, :2]
        opp = _into_outline(opp, radius, world)
        # Each half of the overlap to each robot, then both back onto the field; a few rounds
        # settle two robots squeezed into a corner.
        # A round that moves neither robot leaves them at a fixed point: the rest would too.
        for _ in range(_CLAMP_ROUNDS):
            mid = (opp + own) / 2.0
            new_opp = _into_outline(_apart(opp, mid, radius), radius, world)
            new_own = _into_outline(_apart(own, mid, radius), radius, world)
            settled = np.array_equal(new_opp, opp) and np.array_equal(new_own, own)
            opp, own = new_opp, new_own
            if settled:
                break
        opponent[has_opp, :2] = opp
        pose[has_opp, :2] = own
    gap = radius + world.ball.radius
    ball = _apart(ball, pose[:, :2], gap)
    if np.any(has_opp):
        ball[has_opp] = _apart(ball[has_opp], opponent[has_opp, :2], gap)
    return pose, ball, opponent


def check_frames(
    robot_pose: object,
    ball_xy: object,
    opponent_pose: object,
    turn_rate: object,
    world: WorldSpec,
    clamp: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The scene of each frame to render, checked: validated copies of its arrays.

    Parameters
    ----------
    robot_pose, ball_xy, opponent_pose, turn_rate, world, clamp
        As :func:`linescan.world.render.render` takes them.

    Returns
    -------
    robot_pose : numpy.ndarray of float, shape (N, 3)
    ball_xy : numpy.ndarray of float, shape (N, 2)
        NaN rows: no ball.
    opponent_pose : numpy.ndarray of float, shape (N, 3)
        NaN rows: no opponent.
    turn_rate : numpy.ndarray of float, shape (N,)

    Raises
    ------
    InputError
        On malformed arrays, frame counts that disagree, infinite values or non-finite poses and
        turn rates, a turn faster than the blur is modelled for, and (unless ``clamp``, which
        moves them to contact instead) bodies off the field, crossing a wall or overlapping.
    """
    pose = np.array(as_rows(robot_pose, 3, "robot_pose"), dtype=float)
    n = pose.shape[0]
    if n == 0:
        raise InputError("robot_pose holds no frames")
    if not np.all(np.isfinite(pose)):
        raise InputError(f"robot_pose must be finite (frame {first_frame(~np.isfinite(pose))})")
    if clamp:
        ball = object_rows(ball_xy, 2, "ball_xy", n)
        opponent = object_rows(opponent_pose, 3, "opponent_pose", n)
        pose, ball, opponent = clamp_to_contact(pose, ball, opponent, world)
        return pose, ball, opponent, _check_turn_rate(turn_rate, n, world)
    robot_r = world.robot.radius
    on_field = disc_fits(pose[:, :2], robot_r - _TOUCH, world)
    if not np.all(on_field):
        i = first_frame(~on_field)
        raise InputError(
            f"robot_pose of frame {i} ({pose[i, 0]:.4g}, {pose[i, 1]:.4g}) puts the robot's body"
            " outside the field or across a wall: it must be clear of every wall by its radius"
            f" ({robot_r:g} m), on the playing area, in a goal box or across a goal mouth"
        )

    ball = object_rows(ball_xy, 2, "ball_xy", n)
    has_ball = np.isfinite(ball[:, 0])
    ball_r = world.ball.radius
    bad = has_ball & ~disc_fits(ball, ball_r - _TOUCH, world)
    if np.any(bad):
        i = first_frame(bad)
        raise InputError(
            f"ball_xy of frame {i} ({ball[i, 0]:.4g}, {ball[i, 1]:.4g}) is off the field or"
            f" crosses a wall: the ball must be clear of every wall by its radius ({ball_r:g} m),"
            " on the playing area, in a goal box or across a goal mouth"
        )
    gap = np.hypot(*(ball - pose[:, :2]).T)
    if np.any(has_ball & (gap < ball_r + robot_r - _TOUCH)):
        i = first_frame(has_ball & (gap < ball_r + robot_r - _TOUCH))
        raise InputError(f"ball_xy of frame {i} overlaps the robot (centres {gap[i]:.4g} m apart)")

    opponent = object_rows(opponent_pose, 3, "opponent_pose", n)
    has_opp = np.isfinite(opponent[:, 0])
    bad = has_opp & ~disc_fits(opponent[:, :2], robot_r - _TOUCH, world)
    if np.any(bad):
        raise InputError(
            f"opponent_pose of frame {first_frame(bad)} puts its body outside the field or"
            " across a wall"
        )
    gap = np.hypot(*(opponent[:, :2] - pose[:, :2]).T)
    bad = has_opp & (gap < 2.0 * robot_r - _TOUCH)
    if np.any(bad):
        raise InputError(f"opponent_pose of frame {first_frame(bad)} overlaps the robot")
    gap = np.hypot(*(opponent[:, :2] - ball).T)
    bad = has_opp & has_ball & (gap < ball_r + robot_r - _TOUCH)
    if np.any(bad):
        raise InputError(f"opponent_pose of frame {first_frame(bad)} overlaps the ball")

    return pose, ball, opponent, _check_turn_rate(turn_rate, n, world)


def _check_turn_rate(turn_rate: object, n: int, world: WorldSpec) -> np.ndarray:
    """Validated turn rates, shape (n,)."""
    if turn_rate is None:
        omega = np.zeros(n)
    else:
        try:
            omega = np.array(np.broadcast_to(np.asarray(turn_rate, dtype=float), (n,)))
        except (TypeError, ValueError) as exc:
            raise InputError(
                f"turn_rate must be a number or shape ({n},); got {np.shape(turn_rate)}"
            ) from exc
        if not np.all(np.isfinite(omega)):
            raise InputError(f"turn_rate must be finite (frame {first_frame(~np.isfinite(omega))})")
        limit = world.camera.max_blur_turn_rate
        too_fast = np.abs(omega) > limit
        if np.any(too_fast):
            i = first_frame(too_fast)
            raise InputError(
                f"turn_rate of frame {i} ({omega[i]:g} rad/s) is faster than the motion blur is"
                f" modelled for (|ω| ≤ camera.max_blur_turn_rate = {limit:g} rad/s; a Khepera"
                f" turns at most {world.robot.max_turn_rate:.1f} rad/s)"
            )
    return omega
