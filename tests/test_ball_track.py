"""The ball filter on synthetic sequences: a ball at a known place while the robot turns."""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from khepera import KHEPERA, observation
from linescan.errors import InputError
from linescan.modeling.ball_track import (
    DEFAULT_BALL_TRACK,
    BallTrackConfig,
    BallTracker,
    Side,
    TrackStatus,
)
from linescan.optics import angle_to_pixel
from linescan.representations.percept import Percept

PERIOD = 0.05
OFFSET = 0.013
RADIUS = 0.033


def ball_view(ball_xy, pose):
    """True bearing, distance and pixel extent (or (-1, -1)) of a ball seen from a pose."""
    x, y, theta = pose
    camera = np.array([x + OFFSET * math.cos(theta), y + OFFSET * math.sin(theta)])
    dx, dy = np.asarray(ball_xy) - camera
    bearing = (math.atan2(dy, dx) - theta + math.pi) % (2 * math.pi) - math.pi
    distance = math.hypot(dx, dy)
    half = math.asin(RADIUS / distance)
    if abs(bearing) > math.pi / 2 - half:
        return bearing, distance, (-1, -1)
    left = float(angle_to_pixel(bearing + half, KHEPERA))
    right = float(angle_to_pixel(bearing - half, KHEPERA))
    first, last = max(math.floor(left), 0), min(math.ceil(right) - 1, 63)
    if first > 63 or last < 0 or first > last:
        return bearing, distance, (-1, -1)
    return bearing, distance, (first, last)


def spin(omega, n_frames, ball_xy=(0.3, 0.05), visible=None, start=0.0):
    """A robot turning on the spot at ``omega`` rad/s from heading ``start``; frames of it.

    Each frame's image is taken at mid-exposure, ``image_lag`` before its encoder reading (as
    the simulator has it); its bearing and distance are the ball's at the encoder reading.
    """
    half_base = 0.5 * KHEPERA.wheel_base
    out = []
    for k in range(n_frames):
        theta = start + omega * PERIOD * k
        wheel = omega * half_base * PERIOD * k / KHEPERA.pulse_length
        encoders = np.array([[-round(wheel), round(wheel)]], dtype=np.int64)
        bearing, distance, _ = ball_view(ball_xy, (0.0, 0.0, theta))
        # The first frame is at rest (the tracker takes it so): no lag in its image.
        lag = DEFAULT_BALL_TRACK.image_lag if k else 0.0
        *_, extent = ball_view(ball_xy, (0.0, 0.0, theta - omega * lag))
        seen = extent[0] >= 0 and (visible is None or visible(k))
        out.append((k * PERIOD, encoders, seen, extent if seen else (-1, -1), bearing, distance))
    return out


def run(tracker, frames):
    tracks = []
    for time, encoders, seen, extent, _, _ in frames:
        tracks.append(tracker.step(time, encoders, np.array([seen]), np.array([extent])))
    return tracks


def test_config_defaults_are_pinned():
    cfg = DEFAULT_BALL_TRACK
    assert (cfg.ball_diameter, cfg.camera_offset, cfg.bearing_noise) == (0.066, 0.013, 0.01)
    assert (cfg.gate, cfg.confirm_hits, cfg.coast_frames) == (13.8, 3, 4)
    assert (cfg.distance_noise, cfg.partial_bearing_noise, cfg.bearing_accel) == (0.4, 0.5, 1.5)
    assert (cfg.coast_bearing_sd, cfg.max_bearing_sd, cfg.max_age) == (0.04, 0.8, 6.0)
    assert (cfg.gate_bearing_sd, cfg.image_lag) == (0.3, 0.010)


@pytest.mark.parametrize(
    "change",
    [
        {"gate": 0.0},
        {"gate": float("nan")},
        {"bearing_noise": -1.0},
        {"confirm_hits": 0},
        {"confirm_hits": 1.5},
        {"coast_frames": 2.0},
        {"max_distance": 0.01},
        {"slip": True},
        {"slip": "0.02"},
    ],
)
def test_config_refuses_bad_numbers(change):
    with pytest.raises(InputError, match="BallTrackConfig"):
        BallTrackConfig(**change)


def test_prediction_follows_a_turn_when_the_ball_is_not_measured():
    # Seen for three frames, then hidden: the odometry alone must carry the bearing.
    frames = spin(1.5, 12, ball_xy=(0.3, 0.0), visible=lambda k: k < 4, start=-0.05)
    tracks = run(BallTracker(KHEPERA), frames)
    assert tracks[3].status[0] == TrackStatus.CONFIRMED
    errors = [abs(t.bearing[0] - f[4]) for t, f in zip(tracks[4:], frames[4:], strict=True)]
    # Within three pixels while the turn carries the ball 0.6 rad across and out of the view.
    assert max(errors) < 0.03
    assert tracks[3].bearing[0] - tracks[-1].bearing[0] > 0.6
    distances = [abs(t.distance[0] - f[5]) for t, f in zip(tracks[1:], frames[1:], strict=True)]
    assert max(distances) < 0.06


def test_the_track_coasts_in_view_then_reports_the_side_it_left_by():
    # A far ball, narrow, so that its bearing is sharp; coasting allowed to 0.1 rad.
    frames = spin(1.5, 14, ball_xy=(0.6, 0.0), visible=lambda k: k < 5, start=-0.1)
    tracks = run(BallTracker(KHEPERA, BallTrackConfig(coast_bearing_sd=0.1)), frames)
    in_fov = [abs(f[4]) < KHEPERA.fov / 2 for f in frames]
    coasting = [t.in_view[0] for t, inside in zip(tracks[5:], in_fov[5:], strict=True) if inside]
    assert coasting and all(coasting)
    # Turning left, the ball leaves by the right (negative bearings).
    out = [t for t, inside in zip(tracks, in_fov, strict=True) if not inside and t.status[0]]
    assert out and all(t.left_side[0] == Side.RIGHT for t in out)
    assert out[-1].since_left[0] == pytest.approx(PERIOD * (len(out) - 1))
    assert not any(t.in_view[0] for t in out)
    assert np.all(tracks[-1].extent == -1)


def test_one_false_ball_does_not_capture_the_track():
    frames = spin(0.0, 12, ball_xy=(0.3, 0.0))
    tracker = BallTracker(KHEPERA)
    tracks = run(tracker, frames[:6])
    time, encoders = frames[6][0], frames[6][1]
    false = tracker.step(time, encoders, np.array([True]), np.array([[2, 6]]))
    assert not false.measured[0]
    assert false.status[0] == TrackStatus.CONFIRMED
    assert abs(false.bearing[0] - tracks[-1].bearing[0]) < 0.01
    later = run(tracker, frames[7:])
    assert all(t.measured[0] for t in later)


def test_a_persistent_new_ball_restarts_the_track():
    tracker = BallTracker(KHEPERA)
    run(tracker, spin(0.0, 5, ball_xy=(0.3, 0.0)))
    moved = [
        tracker.step(PERIOD * (5 + k), np.zeros((1, 2)), np.array([True]), np.array([[2, 6]]))
        for k in range(4)
    ]
    assert [bool(t.measured[0]) for t in moved] == [False, True, True, True]
    assert moved[-1].status[0] == TrackStatus.CONFIRMED
    assert moved[-1].bearing[0] > 0.2


def test_a_tentative_track_is_not_believed_in_view():
    tracker = BallTracker(KHEPERA)
    first = tracker.step(0.0, np.zeros((1, 2)), np.array([True]), np.array([[30, 34]]))
    assert first.status[0] == TrackStatus.TENTATIVE and not first.in_view[0]
    assert 0 < first.confidence[0] < 0.6
    second = tracker.step(PERIOD, np.zeros((1, 2)), np.array([True]), np.array([[30, 34]]))
    assert second.status[0] == TrackStatus.TENTATIVE and not second.in_view[0]
    # The third agreeing sighting (confirm_hits = 3) confirms it.
    third = tracker.step(2 * PERIOD, np.zeros((1, 2)), np.array([True]), np.array([[30, 34]]))
    assert third.status[0] == TrackStatus.CONFIRMED and third.in_view[0]
    assert third.confidence[0] > second.confidence[0]
    assert second.confidence[0] > first.confidence[0]
    assert third.extent[0, 0] <= 32 <= third.extent[0, 1]


@pytest.mark.parametrize(
    "odd",
    [
        {"time": 0.05},  # time standing still with the wheels moving
        {"time": -0.5},  # time running backwards
        {"time": 3.0},  # a gap
        {"time": float("nan")},
        {"encoders": [[-40000, 40000]]},  # a turn no wheel can make in a frame
    ],
)
def test_odd_input_resets_and_is_reported(odd):
    tracker = BallTracker(KHEPERA)
    run(tracker, spin(0.0, 3, ball_xy=(0.3, 0.0)))
    encoders = np.asarray(odd.get("encoders", [[5, -5]]))
    track = tracker.step(odd.get("time", 0.05), encoders, np.array([False]), np.array([[-1, -1]]))
    assert track.reset[0]
    assert track.status[0] == TrackStatus.NONE
    assert not track.in_view[0]


def test_a_placement_resets_through_update():
    tracker = BallTracker(KHEPERA)
    seen = Percept.from_labels(np.r_[np.zeros(30), np.ones(5), np.zeros(29)][np.newaxis])
    tracker.update(observation(time=0.0), seen)
    tracker.update(observation(time=0.05), seen)
    placed = tracker.update(observation(time=0.1, placement=[0.0, 0.0, 0.0]), seen)
    assert placed.reset[0] and placed.status[0] == TrackStatus.TENTATIVE


def test_a_seen_ball_with_a_nan_or_outside_extent_is_no_measurement():
    tracker = BallTracker(KHEPERA)
    for extent in ([np.nan, 3.0], [60, 70], [9, 4]):
        track = tracker.step(0.0, np.zeros((1, 2)), np.array([True]), np.array([extent]))
        assert track.status[0] == TrackStatus.NONE
        assert not track.measured[0]


def test_shapes_and_robot_count_are_checked():
    tracker = BallTracker(KHEPERA)
    with pytest.raises(InputError, match="encoders"):
        tracker.step(0.0, np.zeros(2), np.array([False]), np.full((1, 2), -1))
    with pytest.raises(InputError, match="ball_seen"):
        tracker.step(0.0, np.zeros((2, 2)), np.array([False]), np.full((1, 2), -1))
    with pytest.raises(InputError, match="time must be one number"):
        tracker.step(np.zeros(3), np.zeros((2, 2)), np.zeros(2, bool), np.full((2, 2), -1))
    tracker.step(0.0, np.zeros((1, 2)), np.array([False]), np.full((1, 2), -1))
    with pytest.raises(InputError, match="follows 1 robots"):
        tracker.step(0.05, np.zeros((2, 2)), np.zeros(2, bool), np.full((2, 2), -1))
    with pytest.raises(InputError, match="BallTrackConfig"):
        BallTracker(KHEPERA, config={"gate": 3})


def test_predict_leaves_the_state_alone():
    tracker = BallTracker(KHEPERA)
    frames = spin(2.0, 4, start=-0.25)
    run(tracker, frames[:3])
    guess = tracker.predict(frames[3][0], frames[3][1])
    again = tracker.predict(frames[3][0], frames[3][1])
    assert guess.bearing[0] == again.bearing[0]
    step = run(tracker, frames[3:])[0]
    assert abs(step.bearing[0] - guess.bearing[0]) < 0.03


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.one_of(st.floats(-0.2, 0.2), st.just(float("nan"))),
            st.integers(-3000, 3000),
            st.integers(-3000, 3000),
            st.booleans(),
            st.integers(-5, 70),
            st.integers(0, 40),
        ),
        min_size=1,
        max_size=25,
    )
)
def test_never_nan(steps):
    tracker = BallTracker(KHEPERA)
    time = 0.0
    encoders = np.zeros((1, 2), dtype=np.int64)
    for dt, left, right, seen, first, width in steps:
        time += dt
        encoders = encoders + np.array([[left, right]])
        extent = np.array([[first, first + width]])
        track = tracker.step(time, encoders, np.array([seen]), extent)
        for item in fields(track):
            value = np.asarray(getattr(track, item.name), dtype=float)
            assert np.all(np.isfinite(value)), item.name
        assert 0.0 <= track.confidence[0] <= 1.0


def test_batched_robots_are_independent():
    one = BallTracker(KHEPERA)
    both = BallTracker(KHEPERA)
    a = spin(2.0, 6, start=-0.25)
    b = spin(-1.0, 6, ball_xy=(0.2, -0.1))
    for fa, fb in zip(a, b, strict=True):
        single = one.step(fa[0], fa[1], np.array([fa[2]]), np.array([fa[3]]))
        pair = both.step(
            fa[0],
            np.vstack([fa[1], fb[1]]),
            np.array([fa[2], fb[2]]),
            np.array([fa[3], fb[3]]),
        )
        assert pair.bearing[0] == pytest.approx(single.bearing[0])
        assert pair.status[0] == single.status[0]


@settings(max_examples=60, deadline=None)
@given(
    st.integers(0, 63),
    st.integers(0, 63),
    st.one_of(st.just(float("nan")), st.floats(0.04, 1.2)),
)
def test_the_kernel_reads_extents_as_ball_in_view_does(a, b, remembered):
    # The compiled measurement against the behaviours' ball geometry (modeling.ball), the oracle.
    from linescan.modeling.ball import ball_in_view
    from linescan.modeling.ball_track.kernel import measure_row
    from linescan.modeling.ball_track.layout import parameter_vector
    from linescan.optics import pixel_edges

    first, last = min(a, b), max(a, b)
    percept = Percept(
        ball_seen=np.array([True]),
        ball_centre=np.array([(first + last) / 2.0]),
        ball_extent=np.array([[first, last]]),
    )
    _, bearing, distance = ball_in_view(percept, KHEPERA, RADIUS, np.array([remembered]))
    tracked = not math.isnan(remembered)
    got = measure_row(
        first,
        last,
        pixel_edges(KHEPERA),
        0.0 if not tracked else remembered,
        tracked,
        0.0,
        parameter_vector(KHEPERA, DEFAULT_BALL_TRACK),
    )
    cfg = DEFAULT_BALL_TRACK
    expected_distance = min(max(distance[0], cfg.min_distance), cfg.max_distance)
    assert got[1] == pytest.approx(expected_distance)
    if cfg.min_distance <= distance[0] <= cfg.max_distance:
        assert got[0] == pytest.approx(bearing[0])


def confirmed_on(ball_xy, config=DEFAULT_BALL_TRACK):
    """A tracker with a confirmed track on a far ball, the robot standing for 20 frames."""
    tracker = BallTracker(KHEPERA, config)
    run(tracker, spin(0.0, 20, ball_xy=ball_xy))
    return tracker


def test_refused_balls_that_disagree_restart_nothing():
    # Two refusals in a row would restart the track, if they were of one ball.
    tracker = confirmed_on((1.0, 0.0), BallTrackConfig(confirm_hits=2))
    for k, extent in enumerate([[2, 6], [58, 61]]):
        track = tracker.step(PERIOD * (20 + k), np.zeros((1, 2)), np.array([True]), [extent])
        assert not track.measured[0]
        assert track.status[0] == TrackStatus.CONFIRMED and abs(track.bearing[0]) < 0.01


def test_refused_balls_that_agree_restart_the_track_confirmed():
    tracker = confirmed_on((1.0, -0.25), BallTrackConfig(confirm_hits=2))
    tracks = [
        tracker.step(PERIOD * (20 + k), np.zeros((1, 2)), np.array([True]), [[2, 6]])
        for k in range(2)
    ]
    assert [bool(t.measured[0]) for t in tracks] == [False, True]
    # Seen twice, the new ball is confirmed at once.
    assert tracks[-1].status[0] == TrackStatus.CONFIRMED and tracks[-1].bearing[0] > 0.2


def test_a_ball_driven_into_is_pushed_ahead_not_passed_through():
    tracker = BallTracker(KHEPERA)
    run(tracker, spin(0.0, 20, ball_xy=(0.15, 0.0)))
    # Drive straight on 0.2 m in 10 frames, the ball unseen: it cannot go inside the body.
    step = 0.02 / KHEPERA.pulse_length
    for k in range(1, 11):
        counts = np.array([[round(step * k), round(step * k)]])
        track = tracker.step(PERIOD * (20 + k), counts, np.array([False]), [[-1, -1]])
    reach = KHEPERA.body_radius + RADIUS - OFFSET
    assert abs(track.bearing[0]) < 1e-6
    assert track.distance[0] >= reach - 1e-9
    assert track.distance[0] <= reach + 0.05


def test_a_vague_track_takes_in_no_ball_but_keeps_the_side_it_left_by():
    # Turning left fast, the ball leaves by the right; the unmeasured track grows vague.
    frames = spin(4.0, 30, ball_xy=(0.6, 0.0), visible=lambda k: k < 4, start=-0.1)
    tracker = BallTracker(KHEPERA)
    tracks = run(tracker, frames)
    vague = [t for t in tracks if t.bearing_sd[0] > DEFAULT_BALL_TRACK.gate_bearing_sd]
    assert vague and all(t.status[0] == TrackStatus.CONFIRMED for t in vague[:1])
    # Dropped once too vague, the track still says where the ball went.
    assert tracks[-1].status[0] == TrackStatus.NONE and any(t.reset[0] for t in tracks)
    assert tracks[-1].left_side[0] == Side.RIGHT and tracks[-1].since_left[0] > 0
    # A ball seen by a vague (not yet dropped) track starts a new, tentative track.
    tracker = BallTracker(KHEPERA)
    run(tracker, frames[:12])
    before = tracker.predict(12 * PERIOD, frames[12][1])
    assert before.status[0] == TrackStatus.CONFIRMED and 0.3 < before.bearing_sd[0] < 0.8
    fresh = tracker.step(12 * PERIOD, frames[12][1], np.array([True]), np.array([[30, 33]]))
    assert fresh.status[0] == TrackStatus.TENTATIVE and fresh.measured[0]


def test_hits_count_the_sightings_a_track_took_in():
    tracker = BallTracker(KHEPERA)
    assert run(tracker, spin(0.0, 1, visible=lambda k: False))[0].hits[0] == 0
    tracker.reset()
    tracks = run(tracker, spin(0.0, 5, ball_xy=(0.3, 0.0)))
    assert [int(t.hits[0]) for t in tracks] == [1, 2, 3, 4, 5]
    # A refused ball adds nothing; a restart on two agreeing refusals counts them.
    tracker = confirmed_on((1.0, -0.25), BallTrackConfig(confirm_hits=2))
    before = int(tracker.predict(PERIOD * 20, np.zeros((1, 2))).hits[0])
    restarted = [
        tracker.step(PERIOD * (20 + k), np.zeros((1, 2)), np.array([True]), [[2, 6]])
        for k in range(2)
    ]
    assert before > 2 and [int(t.hits[0]) for t in restarted] == [before, 2]


def test_the_kernel_layout_names_each_column_once():
    from linescan.modeling.ball_track.layout import (
        FILTERS,
        N_TRACK_SLOTS,
        ROBOT_NUMBERS,
        Count,
        Out,
        Param,
        Slot,
        columns,
        parameter_vector,
    )

    assert columns("C", ("a", "b")).b == 1
    for layout in (Slot, Count, Out, Param):
        assert tuple(layout) == tuple(range(len(layout)))
        assert len(set(layout._fields)) == len(layout)
    # a reset clears the filter and when it was seen, not the clock nor the counters
    assert Slot._fields[N_TRACK_SLOTS - 1] == "seen_at" and Slot.time >= N_TRACK_SLOTS
    # the flags are neighbours (one comparison reads them), the extent too
    assert (Out.measured, Out.reset) == (Out.in_view + 1, Out.in_view + 2)
    assert Out.last == Out.first + 1
    assert Slot.encoder_right == Slot.encoder_left + 1
    # each filter's slots: the quantity, its rate, and their covariance
    assert FILTERS == (
        (
            Slot.bearing,
            Slot.bearing_rate,
            Slot.var_bearing,
            Slot.cov_bearing_rate,
            Slot.var_bearing_rate,
        ),
        (
            Slot.distance,
            Slot.distance_rate,
            Slot.var_distance,
            Slot.cov_distance_rate,
            Slot.var_distance_rate,
        ),
    )
    config = BallTrackConfig(gate=9.0, confirm_hits=2)
    p = parameter_vector(KHEPERA, config)
    assert p.dtype == np.float64 and p.shape == (len(Param),)
    assert Param._fields == (*(f.name for f in fields(BallTrackConfig)), *ROBOT_NUMBERS)
    assert (p[Param.gate], p[Param.confirm_hits]) == (9.0, 2.0)
    assert p[Param.ball_radius] == 0.5 * config.ball_diameter == RADIUS
    assert (p[Param.wheel_base], p[Param.pulse_length]) == (
        KHEPERA.wheel_base,
        KHEPERA.pulse_length,
    )
    assert p[Param.n_pixels] == KHEPERA.n_pixels
    assert p[Param.half_fov] == 0.5 * KHEPERA.fov
