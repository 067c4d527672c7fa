"""The ball filter's compiled kernel: one frame of every robot's track in one loop.

:func:`track_kernel` runs the steps of :mod:`linescan.modeling.ball_track` for each robot, one
small function a step (odometry, prediction, measurement and gate, counters, restart, books);
every function is compiled through :func:`linescan.jit.jit` (numba where it is installed, the
same code as Python where it is not). The arrays it reads and writes are laid out by
:mod:`linescan.modeling.ball_track.layout`: ``state[i, Slot.bearing]``, ``p[Param.gate]``.
"""

from __future__ import annotations

import math

from linescan.jit import jit
from linescan.modeling.ball_track.config import Side, TrackStatus
from linescan.modeling.ball_track.layout import FILTERS, N_TRACK_SLOTS, Count, Out, Param, Slot
from linescan.modeling.odometry import COUNTER_BITS, wheel_turn, wrap_counts

__all__ = ["agrees_with_candidate", "measure_row", "moved_point", "track_kernel"]

# The arc's turn, the formula of linescan.modeling.odometry, compiled into the kernel.
_wheel_turn = jit(wheel_turn, inline=True)


@jit
def _wrap_scalar(angle):  # pragma: no cover - compiled
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@jit(inline=True)
def _clip(value, low, high):  # pragma: no cover - compiled
    return min(max(value, low), high)


@jit
def _to_pixel(angle, p):  # pragma: no cover - compiled
    # The pinhole map's inverse (linescan.optics.angle_to_pixel) for one angle.
    return 0.5 * p[Param.n_pixels] - math.tan(angle) / p[Param.plane_scale]


@jit
def _clear_row(state, counts, i):  # pragma: no cover - compiled
    for k in range(N_TRACK_SLOTS):
        state[i, k] = 0.0
    for k in range(len(Count)):
        counts[i, k] = 0


@jit
def measure_row(first, last, edges, distance_before, tracked, turn_rate, p):  # pragma: no cover
    """Bearing, distance and their variances of one ball extent (as modeling.ball.ball_in_view).

    A ball cut by a border shows one true edge: its distance is at most the remembered one and
    its centre lies ``asin(r / d)`` inside the edge it shows.
    """
    radius = p[Param.ball_radius]
    n = int(p[Param.n_pixels])
    left, right = edges[first], edges[last + 1]
    half = 0.5 * (left - right)
    width_distance = radius / math.sin(max(half, 1e-6))
    cut_left, cut_right = first == 0, last == n - 1
    distance = width_distance
    if cut_left or cut_right:
        remembered = distance_before if tracked else width_distance
        distance = min(width_distance, remembered)
    if cut_left and cut_right:
        distance = min(distance, radius / math.sin(p[Param.half_fov]))
    # No nearer than a ball touching the body, as modeling.ball.ball_in_view has it.
    distance = max(distance, p[Param.body_radius] + radius)
    inside = math.asin(min(radius / distance, 1.0))
    bearing = 0.5 * (left + right)
    if cut_left and not cut_right:
        bearing = right + inside
    elif cut_right and not cut_left:
        bearing = left - inside
    elif cut_left and cut_right:
        bearing = 0.0
    distance = _clip(distance, p[Param.min_distance], p[Param.max_distance])
    cut = cut_left or cut_right
    # A recogniser may label only part of the ball: the wider it looks, the more its labelled
    # centre may be off.
    half_width = math.asin(min(radius / distance, 1.0))
    sd = p[Param.cut_bearing_noise] if cut else p[Param.bearing_noise]
    bearing_var = (sd + p[Param.partial_bearing_noise] * half_width) ** 2
    if cut_left and cut_right:
        # A ball filling the view covers both image borders: its centre lies within
        # half_width − half_fov of the axis (a uniform spread over that interval).
        spread = max(half_width - p[Param.half_fov], p[Param.cut_bearing_noise])
        bearing_var = spread * spread / 3.0
    relative = p[Param.cut_distance_noise] if cut else p[Param.distance_noise]
    relative += p[Param.blur_distance_noise] * abs(turn_rate)
    return bearing, distance, bearing_var, (relative * distance) ** 2


@jit
def moved_point(bearing, distance, travel_left, travel_right, turn, p):  # pragma: no cover
    """A ball point (bearing, distance from the camera) moved into the camera frame after a step.

    The point is taken into the old centre frame, moved by the arc of the step (its chord) and
    turned into the new frame; a ball the robot drives into is pushed ahead of its body, never
    inside it.
    """
    offset = p[Param.camera_offset]
    qx = offset + distance * math.cos(bearing)
    qy = distance * math.sin(bearing)
    mean_travel = 0.5 * (travel_left + travel_right)
    half_turn = 0.5 * turn
    chord = mean_travel * (math.sin(half_turn) / half_turn if half_turn != 0.0 else 1.0)
    qx -= chord * math.cos(half_turn)
    qy -= chord * math.sin(half_turn)
    cx = math.cos(turn) * qx + math.sin(turn) * qy
    cy = -math.sin(turn) * qx + math.cos(turn) * qy
    reach = p[Param.body_radius] + p[Param.ball_radius]
    from_centre = math.hypot(cx, cy)
    if from_centre < reach:
        if from_centre > 0.0:
            cx, cy = cx * reach / from_centre, cy * reach / from_centre
        else:
            cx, cy = reach, 0.0
    rx = cx - offset
    return math.atan2(cy, rx), math.hypot(rx, cy)


@jit
def agrees_with_candidate(state, i, z_b, z_d, r_b, r_d, now, p):  # pragma: no cover
    """Whether a refused measurement lies inside the gate of the last refused one (moved)."""
    elapsed = now - state[i, Slot.candidate_at]
    if not 0.0 < elapsed <= p[Param.max_step_time]:
        return False
    # The new ball's unknown motion since: its rates' initial spread over the time between.
    s_b = state[i, Slot.candidate_var_bearing] + r_b
    s_b += (p[Param.initial_bearing_rate_sd] * elapsed) ** 2
    s_d = state[i, Slot.candidate_var_distance] + r_d
    s_d += (p[Param.initial_distance_rate_sd] * elapsed) ** 2
    nu_b = _wrap_scalar(z_b - state[i, Slot.candidate_bearing])
    nu_d = z_d - state[i, Slot.candidate_distance]
    return nu_b * nu_b / s_b + nu_d * nu_d / s_d <= p[Param.gate]


#: Half the range of the robot's wheel counters (:data:`linescan.modeling.odometry.COUNTER_BITS`).
_HALF_COUNTER = float(2 ** (COUNTER_BITS - 1))


@jit(inline=True)
def _odometry(state, counts, i, now, encoders, placed, p):  # pragma: no cover - compiled
    """The step since the last frame: ``(now, dt, travel_left, travel_right, turn, reset)``.

    The time and counters are kept for the next frame where finite (a NaN time reads as the
    last one). Time standing still is a track's first frame (``dt`` 0); odd input (time running
    backwards, a gap, NaN counters, a turn no wheel can make, a placement) clears the track and
    is no motion; ``reset`` says whether it cleared a track.
    """
    dt = now - state[i, Slot.time] if math.isfinite(now) else -1.0
    # Differences across the counters' rollover (the one formula, odometry.wrap_counts).
    pulses_left = wrap_counts(encoders[i, 0] - state[i, Slot.encoder_left], _HALF_COUNTER)
    pulses_right = wrap_counts(encoders[i, 1] - state[i, Slot.encoder_right], _HALF_COUNTER)
    travel_left = pulses_left * p[Param.pulse_length]
    travel_right = pulses_right * p[Param.pulse_length]
    if math.isfinite(encoders[i, 0]) and math.isfinite(encoders[i, 1]):
        state[i, Slot.encoder_left], state[i, Slot.encoder_right] = encoders[i, 0], encoders[i, 1]
    if math.isfinite(now):
        state[i, Slot.time] = now
    else:
        now = state[i, Slot.time]
    odd = not (math.isfinite(travel_left) and math.isfinite(travel_right))
    if odd:
        travel_left = travel_right = 0.0
    turn = _wheel_turn(travel_left, travel_right, p[Param.wheel_base])
    first = dt == 0.0
    moved = travel_left != 0.0 or travel_right != 0.0
    odd = odd or abs(turn) > p[Param.max_step_turn] or placed
    odd = odd or (not first and not (0.0 < dt <= p[Param.max_step_time])) or (first and moved)
    reset = False
    if odd:
        reset = counts[i, Count.status] != TrackStatus.NONE
        _clear_row(state, counts, i)
        travel_left = travel_right = turn = 0.0
    if odd or first:
        dt = 0.0
    return now, dt, travel_left, travel_right, turn, reset


@jit(inline=True)
def _grown(pxx, pxr, prr, dt, accel):  # pragma: no cover - compiled
    """A two-state covariance ``(P_xx, P_xr, P_rr)`` after ``dt`` of white acceleration."""
    q = accel * accel
    return (
        pxx + 2.0 * dt * pxr + dt * dt * prr + q * dt**3 / 3.0,
        pxr + dt * prr + q * dt * dt / 2.0,
        prr + q * dt,
    )


@jit(inline=True)
def _predict(state, counts, i, now, dt, travel_left, travel_right, turn, p):  # pragma: no cover
    """Move a robot's track by the step and the ball's own rates; whether it was dropped.

    A track that grows too vague or too old is dropped (it keeps the side the ball left by).
    """
    bearing, moved_distance = moved_point(
        state[i, Slot.bearing], state[i, Slot.distance], travel_left, travel_right, turn, p
    )
    # The ball's own motion: constant rates.
    state[i, Slot.bearing] = _wrap_scalar(bearing + dt * state[i, Slot.bearing_rate])
    distance = moved_distance + dt * state[i, Slot.distance_rate]
    state[i, Slot.distance] = _clip(distance, p[Param.min_distance], p[Param.max_distance])
    accels = (p[Param.bearing_accel], p[Param.distance_accel])
    for k in range(len(FILTERS)):
        _, _, pxx, pxr, prr = FILTERS[k]
        state[i, pxx], state[i, pxr], state[i, prr] = _grown(
            state[i, pxx], state[i, pxr], state[i, prr], dt, accels[k]
        )
    # The odometry's own error: each wheel slips by `slip` of its travel.
    wheel_sd = p[Param.slip] * math.hypot(travel_left, travel_right)
    shift_var = (0.5 * wheel_sd) ** 2
    near = max(moved_distance, p[Param.min_distance])
    state[i, Slot.var_bearing] += (wheel_sd / p[Param.wheel_base]) ** 2 + shift_var / (near * near)
    state[i, Slot.var_distance] += shift_var
    too_vague = state[i, Slot.var_bearing] > p[Param.max_bearing_sd] ** 2
    if too_vague or now - state[i, Slot.seen_at] > p[Param.max_age]:
        # Where the ball went outlives the track: the search still needs the side.
        side = counts[i, Count.side]
        _clear_row(state, counts, i)
        counts[i, Count.side] = side
        return True
    return False


@jit(inline=True)
def _corrected(x, rate, pxx, pxr, prr, nu, s):  # pragma: no cover - compiled
    """A two-state filter ``(x, rate)`` and its covariance after an innovation ``nu`` of
    variance ``s``."""
    k0, k1 = pxx / s, pxr / s
    return x + k0 * nu, rate + k1 * nu, (1.0 - k0) * pxx, (1.0 - k0) * pxr, prr - k1 * pxr


@jit(inline=True)
def _gate(state, i, z_b, z_d, r_b, r_d, p):  # pragma: no cover - compiled
    """Take a measurement into a robot's track if it lies inside its gate; whether it did."""
    s_b = state[i, Slot.var_bearing] + r_b
    s_d = state[i, Slot.var_distance] + r_d
    nu_b = _wrap_scalar(z_b - state[i, Slot.bearing])
    nu_d = z_d - state[i, Slot.distance]
    if not nu_b * nu_b / s_b + nu_d * nu_d / s_d <= p[Param.gate]:
        return False
    innovations = ((nu_b, s_b), (nu_d, s_d))
    for k in range(len(FILTERS)):
        x, rate, pxx, pxr, prr = FILTERS[k]
        nu, s = innovations[k]
        state[i, x], state[i, rate], state[i, pxx], state[i, pxr], state[i, prr] = _corrected(
            state[i, x], state[i, rate], state[i, pxx], state[i, pxr], state[i, prr], nu, s
        )
    state[i, Slot.bearing] = _wrap_scalar(state[i, Slot.bearing])
    max_rate, max_distance_rate = p[Param.max_bearing_rate], p[Param.max_distance_rate]
    state[i, Slot.bearing_rate] = _clip(state[i, Slot.bearing_rate], -max_rate, max_rate)
    low, high = p[Param.min_distance], p[Param.max_distance]
    state[i, Slot.distance] = _clip(state[i, Slot.distance], low, high)
    distance_rate = state[i, Slot.distance_rate]
    state[i, Slot.distance_rate] = _clip(distance_rate, -max_distance_rate, max_distance_rate)
    return True


@jit(inline=True)
def _count(state, counts, i, gated, outside, miss, z_b, z_d, r_b, r_d, now, p):  # pragma: no cover
    """The counters after a frame: a hit, a refusal (kept as the candidate) or a ``miss``."""
    if gated:
        counts[i, Count.hits] += 1
        counts[i, Count.refused] = 0
        counts[i, Count.misses] = 0
        counts[i, Count.candidate] = 0
        state[i, Slot.seen_at] = now
        return
    if outside:
        # Refusals count in a row only while each agrees with the one before (moved by
        # odometry): two different false balls restart nothing.
        follows = counts[i, Count.candidate] != 0 and agrees_with_candidate(
            state, i, z_b, z_d, r_b, r_d, now, p
        )
        counts[i, Count.refused] = counts[i, Count.refused] + 1 if follows else 1
        counts[i, Count.candidate] = 1
        state[i, Slot.candidate_bearing], state[i, Slot.candidate_distance] = z_b, z_d
        state[i, Slot.candidate_var_bearing], state[i, Slot.candidate_var_distance] = r_b, r_d
        state[i, Slot.candidate_at] = now
    if miss:
        counts[i, Count.misses] += 1


@jit(inline=True)
def _restart(state, counts, i, hits, z_b, z_d, r_b, r_d, now, p):  # pragma: no cover - compiled
    """A new, tentative track on a measurement, having seen its ball ``hits`` times."""
    _clear_row(state, counts, i)
    state[i, Slot.bearing], state[i, Slot.distance] = z_b, z_d
    state[i, Slot.var_bearing] = r_b
    state[i, Slot.var_bearing_rate] = p[Param.initial_bearing_rate_sd] ** 2
    state[i, Slot.var_distance] = r_d
    state[i, Slot.var_distance_rate] = p[Param.initial_distance_rate_sd] ** 2
    counts[i, Count.hits] = hits
    counts[i, Count.status] = TrackStatus.TENTATIVE
    state[i, Slot.seen_at] = now


@jit(inline=True)
def _books(state, counts, out, i, now, measured, reset, lag_turn, p):  # pragma: no cover
    """Keep the books of a robot's track and write its answer (column ``i`` of ``out``)."""
    bearing, distance = state[i, Slot.bearing], state[i, Slot.distance]
    # Where this frame's image shows it (centre, extent, in view), not where it is now.
    shown = bearing + lag_turn
    tracked = counts[i, Count.status] != TrackStatus.NONE
    in_fov = abs(shown) < p[Param.half_fov] - p[Param.view_margin]
    if tracked and not in_fov and counts[i, Count.side] == Side.NONE:
        counts[i, Count.side] = Side.LEFT if bearing > 0 else Side.RIGHT
        state[i, Slot.left_at] = now
    if tracked and in_fov:
        counts[i, Count.side] = Side.NONE
    coasting = (
        counts[i, Count.misses] <= p[Param.coast_frames]
        and state[i, Slot.var_bearing] <= p[Param.coast_bearing_sd] ** 2
    )
    in_view = counts[i, Count.status] == TrackStatus.CONFIRMED and in_fov and (measured or coasting)
    out[Out.bearing, i] = bearing
    out[Out.bearing_rate, i] = state[i, Slot.bearing_rate]
    out[Out.distance, i] = distance
    limit = 0.5 * math.pi - 1e-3
    out[Out.centre, i] = _to_pixel(_clip(shown, -limit, limit), p) - 0.5 if tracked else -1.0
    out[Out.first, i] = out[Out.last, i] = -1.0
    if in_view:
        last_pixel = p[Param.n_pixels] - 1.0
        half = math.asin(min(p[Param.ball_radius] / max(distance, 1e-9), 1.0))
        left_edge = _to_pixel(_clip(shown + half, -1.5, 1.5), p)
        right_edge = _to_pixel(_clip(shown - half, -1.5, 1.5), p)
        shown_first = _clip(math.floor(left_edge), 0.0, last_pixel)
        shown_last = _clip(math.ceil(right_edge) - 1.0, 0.0, last_pixel)
        out[Out.first, i] = shown_first
        out[Out.last, i] = max(shown_first, shown_last)
    confident = p[Param.confident_bearing_sd] ** 2
    share = min(counts[i, Count.hits], p[Param.confirm_hits]) / p[Param.confirm_hits]
    sharpness = confident / (confident + state[i, Slot.var_bearing])
    out[Out.confidence, i] = share * sharpness if tracked else 0.0
    left = counts[i, Count.side] != Side.NONE
    out[Out.since_left, i] = now - state[i, Slot.left_at] if left else 0.0
    out[Out.since_seen, i] = now - state[i, Slot.seen_at] if tracked else 0.0
    out[Out.in_view, i] = 1.0 if in_view else 0.0
    out[Out.measured, i] = 1.0 if measured else 0.0
    out[Out.reset, i] = 1.0 if reset else 0.0
    out[Out.bearing_sd, i] = math.sqrt(state[i, Slot.var_bearing]) if tracked else 0.0


@jit
def track_kernel(
    state, counts, time, encoders, seen, extent, placed, edges, p, out
):  # pragma: no cover - compiled
    """One frame of every robot's filter: odometry, prediction, gate, correction, books.

    ``state`` (B, len(Slot)) and ``counts`` (B, len(Count)) are the robots' tracks, updated in
    place; ``out`` (len(Out), B) receives the frame's answer, a row per output; ``p`` is the
    parameter vector (:func:`~linescan.modeling.ball_track.layout.parameter_vector`), ``edges``
    the pixels' edge angles. The other arrays are the frame's inputs of :meth:`BallTracker.step`.
    """
    last_pixel = p[Param.n_pixels] - 1.0
    for i in range(state.shape[0]):
        first_pixel, end_pixel = extent[i, 0], extent[i, 1]
        # A seen ball with a NaN extent, or one outside the image, is no measurement.
        valid = seen[i] and 0.0 <= first_pixel <= end_pixel <= last_pixel
        now, dt, travel_left, travel_right, turn, reset = _odometry(
            state, counts, i, time[i], encoders, placed[i], p
        )
        tracked = counts[i, Count.status] != TrackStatus.NONE
        if tracked and _predict(state, counts, i, now, dt, travel_left, travel_right, turn, p):
            reset = True
            tracked = False
        if counts[i, Count.candidate] != 0:
            state[i, Slot.candidate_bearing], state[i, Slot.candidate_distance] = moved_point(
                state[i, Slot.candidate_bearing],
                state[i, Slot.candidate_distance],
                travel_left,
                travel_right,
                turn,
                p,
            )
        # Measurement and gate.
        status = counts[i, Count.status]
        gated = outside = False
        z_b = z_d = r_b = r_d = 0.0
        turn_rate = turn / dt if dt > 0.0 else 0.0
        # The image shows the ball where it was `image_lag` before the encoder reading.
        lag_turn = turn_rate * p[Param.image_lag]
        if valid:
            z_b, z_d, r_b, r_d = measure_row(
                int(first_pixel),
                int(end_pixel),
                edges,
                state[i, Slot.distance],
                tracked,
                turn_rate,
                p,
            )
            z_b -= lag_turn
            if tracked and state[i, Slot.var_bearing] <= p[Param.gate_bearing_sd] ** 2:
                gated = _gate(state, i, z_b, z_d, r_b, r_d, p)
                outside = not gated
        # Only a frame that should have shown the ball counts as a miss.
        in_fov = abs(state[i, Slot.bearing] + lag_turn) < p[Param.half_fov] - p[Param.view_margin]
        _count(state, counts, i, gated, outside, tracked and in_fov, z_b, z_d, r_b, r_d, now, p)
        # One refused ball leaves a confirmed track alone; `confirm_hits` in a row restart it.
        restart = valid and (
            not tracked
            or not (gated or outside)
            or (outside and status == TrackStatus.TENTATIVE)
            or (outside and counts[i, Count.refused] >= p[Param.confirm_hits])
        )
        if restart:
            # A restart on agreeing refusals has seen the new ball that often: confirmed.
            hits = counts[i, Count.refused] if outside and status == TrackStatus.CONFIRMED else 1
            _restart(state, counts, i, hits, z_b, z_d, r_b, r_d, now, p)
        started = counts[i, Count.status] != TrackStatus.NONE
        if started and counts[i, Count.hits] >= p[Param.confirm_hits]:
            counts[i, Count.status] = TrackStatus.CONFIRMED
        _books(state, counts, out, i, now, gated or restart, reset, lag_turn, p)
