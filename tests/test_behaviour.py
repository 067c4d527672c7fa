"""Behaviours: each one's precondition and commitment, the arbiter's commitment, the ball model."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from khepera import KHEPERA, PITCH, observation
from linescan.behaviour import (
    BEHAVIOURS,
    DEFAULT_BEHAVIOUR,
    Approach,
    Arbiter,
    Avoid,
    BehaviourConfig,
    Dribble,
    Player,
    Search,
    assess,
    wheel_speeds,
)
from linescan.behaviour.config import middle_pixels, pixels_spanning
from linescan.behaviour.situation import push_directions
from linescan.errors import InputError
from linescan.labels import Label
from linescan.modeling import BallMemory, PoseBelief, ball_in_view, goal_heading_error
from linescan.modeling.walls import off_pitch, on_pitch
from linescan.optics import angle_to_pixel
from linescan.representations.percept import Percept

CFG = DEFAULT_BEHAVIOUR
RADIUS = CFG.ball_diameter / 2


def test_defaults_pinned():
    assert CFG.ball_diameter == 0.066
    assert CFG.approach_offset == 0.14
    assert CFG.dribble_distance == 0.22
    assert CFG.avoid_time == 0.6
    assert BEHAVIOURS == (
        "mouth",
        "back-out",
        "wall",
        "avoid",
        "dribble",
        "defend",
        "approach",
        "search",
    )
    assert (CFG.wall_band, CFG.corner_band, CFG.mouth_depth) == (0.03, 0.04, 0.10)
    assert (CFG.push_gap, CFG.wall_margin, CFG.wall_turn_step) == (0.01, 0.004, math.radians(5))
    assert (CFG.back_time, CFG.wedge_margin, CFG.wedge_distance) == (1.0, 0.03, 0.14)
    assert (CFG.own_goal_margin, CFG.defend_offset, CFG.defend_margin) == (0.03, 0.15, 0.05)
    assert (CFG.opponent_memory, CFG.mouth_time, CFG.wall_lean) == (1.0, 1.0, 0.1)
    assert (CFG.wall_exit_distance, CFG.position_correction) == (0.16, 0.3)
    assert (CFG.heading_correction, CFG.goal_trust) == (1.0, 0.6)
    assert (CFG.slip_reading, CFG.slip_share) == (0.85, 0.5)


def _labels_with_ball(bearing: float, distance: float, goal: tuple[int, int] | None = None):
    """One frame's labels: WALL, GOAL pixels over ``goal``, a ball of the given geometry."""
    labels = np.zeros(64, dtype=np.int8)
    if goal is not None:
        labels[goal[0] : goal[1] + 1] = Label.GOAL
    half = math.asin(RADIUS / distance)
    left = angle_to_pixel(min(bearing + half, 1.5), KHEPERA)
    right = angle_to_pixel(max(bearing - half, -1.5), KHEPERA)
    first, last = (
        int(np.clip(round(float(left)), 0, 63)),
        int(np.clip(round(float(right)) - 1, 0, 63)),
    )
    labels[first : last + 1] = Label.BALL
    return labels


def _percept(*frames: np.ndarray) -> Percept:
    return Percept.from_labels(np.stack(frames))


def _empty() -> np.ndarray:
    return np.zeros(64, dtype=np.int8)


@pytest.mark.parametrize("distance", [0.15, 0.3, 0.6])
@pytest.mark.parametrize("bearing", [-0.08, 0.0, 0.05])
def test_ball_in_view_recovers_bearing_and_distance(distance, bearing):
    percept = _percept(_labels_with_ball(bearing, distance))
    seen, got_bearing, got_distance = ball_in_view(percept, KHEPERA, RADIUS, np.array([np.nan]))
    assert seen[0]
    # Whole pixels quantise the edges: a pixel is ~0.01 rad.
    assert abs(got_bearing[0] - bearing) < 0.012
    assert abs(got_distance[0] - distance) / distance < 0.06 + 0.03 * distance / 0.15


def test_cut_ball_takes_remembered_distance_and_a_ball_filling_the_view_is_ahead():
    cut = _labels_with_ball(0.3, 0.2)
    full = np.full(64, Label.BALL, dtype=np.int8)
    percept = _percept(cut, full, _empty())
    seen, bearing, distance = ball_in_view(percept, KHEPERA, RADIUS, np.array([0.2, 0.5, 0.3]))
    assert seen.tolist() == [True, True, False]
    assert distance[0] == pytest.approx(0.2)
    assert 0.2 < bearing[0] < 0.45
    assert bearing[1] == 0.0
    assert distance[1] == pytest.approx(RADIUS / math.sin(KHEPERA.fov / 2))
    assert np.isnan(bearing[2]) and np.isnan(distance[2])


def test_ball_memory_keeps_the_last_sighting_and_forgets_at_placement():
    memory = BallMemory(KHEPERA, CFG.ball_diameter)
    pose = np.array([[0.0, 0.0, 0.0]])
    belief = memory.update(0.0, _percept(_labels_with_ball(0.0, 0.3)), pose, np.array([True]))
    assert belief.seen[0] and belief.age[0] == 0.0
    np.testing.assert_allclose(belief.position[0], [0.3, 0.0], atol=0.02)
    turned = np.array([[0.0, 0.0, math.pi / 2]])
    belief = memory.update(1.0, _percept(_empty()), turned, np.array([False]))
    assert not belief.seen[0] and belief.age[0] == 1.0
    assert belief.bearing[0] == pytest.approx(-math.pi / 2, abs=0.05)
    belief = memory.update(2.0, _percept(_empty()), turned, np.array([True]))
    assert not belief.known[0] and belief.age[0] == math.inf
    with pytest.raises(InputError, match="ball_diameter"):
        BallMemory(KHEPERA, 0.0)
    with pytest.raises(InputError, match="1 frames for 2 robots"):
        memory.update(3.0, _percept(_empty()), np.zeros((2, 3)), np.zeros(2, bool))


def test_ball_memory_without_keep_judges_each_frame_alone():
    memory = BallMemory(KHEPERA, CFG.ball_diameter, confirm=2, keep=False)
    pose = np.array([[0.0, 0.0, 0.0]])
    ball = _percept(_labels_with_ball(0.0, 0.3))
    # A first sighting is taken at once (confirm does not apply: no frame before it counts).
    belief = memory.update(0.0, ball, pose, np.array([False]))
    assert belief.seen[0] and belief.known[0]
    np.testing.assert_allclose(belief.position[0], [0.3, 0.0], atol=0.02)
    # Out of view, the ball is believed nowhere: no bearing for the search to turn towards.
    belief = memory.update(0.05, _percept(_empty()), pose, np.array([False]))
    assert not belief.seen[0] and not belief.known[0]
    assert np.isnan(belief.bearing[0]) and belief.age[0] == math.inf
    # The same frames with the memory: the second keeps the first sighting... once confirmed.
    kept = BallMemory(KHEPERA, CFG.ball_diameter, confirm=2)
    assert not kept.update(0.0, ball, pose, np.array([False])).seen[0]
    assert kept.update(0.05, ball, pose, np.array([False])).seen[0]
    assert kept.update(0.1, _percept(_empty()), pose, np.array([False])).known[0]


def _situation(pose, percept, proximity=None, time=0.0, memory=None, speed=0.1):
    pose = np.atleast_2d(np.asarray(pose, dtype=float))
    n = pose.shape[0]
    belief = PoseBelief(pose, np.full(n, speed), np.zeros(n), np.zeros(n, bool))
    memory = memory or BallMemory(KHEPERA, CFG.ball_diameter)
    ball = memory.update(time, percept, pose, belief.placed)
    obs = observation(n, time=time, proximity=proximity)
    return assess(obs, percept, belief, ball, KHEPERA, PITCH, CFG)


def _make(cls):
    return cls(CFG, KHEPERA, PITCH)


def test_wheel_speeds_turning_first_and_within_the_top_speed():
    speeds = wheel_speeds(np.array([0.3, 0.0, 0.1]), np.array([0.0, 2.0, 20.0]), KHEPERA)
    np.testing.assert_allclose(speeds, [[0.3, 0.3], [-0.052, 0.052], [-0.3, 0.3]])


def test_avoid_starts_on_a_wall_not_on_the_ball_and_commits_for_its_time():
    avoid = _make(Avoid)
    wall = np.zeros((2, 8))
    wall[:, 1] = 900  # s1, +45°: an obstacle front-left
    percept = _percept(_empty(), np.full(64, Label.BALL, dtype=np.int8))
    s = _situation([[0, 0, 0], [0, 0, 0]], percept, proximity=wall)
    assert avoid.precondition(s).tolist() == [True, False]
    assert s.obstacle_side.tolist() == [1.0, 1.0]
    avoid.start(s, np.array([True, False]))
    speeds = avoid.act(s)
    assert speeds[0, 0] > speeds[0, 1]  # turns right, away from the left obstacle
    assert speeds[0].sum() < 0  # and backs off
    later = _situation([[0, 0, 0], [0, 0, 0]], percept, time=CFG.avoid_time - 0.01)
    assert avoid.commitment(later)[0]
    done = _situation([[0, 0, 0], [0, 0, 0]], percept, time=CFG.avoid_time + 0.01)
    assert not avoid.commitment(done)[0]


def test_avoid_starts_on_a_near_opponent_in_the_middle():
    labels = _empty()
    labels[20:40] = Label.ROBOT
    far = _empty()
    far[30:34] = Label.ROBOT
    s = _situation(np.zeros((2, 3)), _percept(labels, far))
    assert _make(Avoid).precondition(s).tolist() == [True, False]


def test_dribble_needs_the_ball_near_ahead_and_in_line_with_the_goal():
    dribble = _make(Dribble)
    # Robot 0 behind the ball on the goal line; robot 1 the same but the ball too far; robot 2
    # in line but facing its own goal (ball between it and the goal it defends).
    poses = [[0.0, 0.0, 0.0], [-0.3, 0.0, 0.0], [0.0, 0.0, math.pi]]
    percept = _percept(
        _labels_with_ball(0.0, 0.15), _labels_with_ball(0.0, 0.45), _labels_with_ball(0.0, 0.15)
    )
    s = _situation(poses, percept)
    assert dribble.precondition(s).tolist() == [True, False, False]
    assert dribble.commitment(s).tolist() == [True, False, False]
    speeds = dribble.act(s)
    assert speeds[0].min() > 0  # drives into the ball


def test_dribble_heads_off_the_ball_away_from_the_goal():
    # The ball straight ahead, the goal to the left of the push line: head right of the ball.
    s = _situation([[0.1, -0.15, 0.0]], _percept(_labels_with_ball(0.0, 0.12)))
    assert s.ball_to_goal[0] > 0.3
    speeds = _make(Dribble).act(s)
    assert speeds[0, 0] > speeds[0, 1]


def test_dribble_commitment_is_looser_than_its_precondition():
    dribble = _make(Dribble)
    # The ball 0.25 m away, 0.3 rad off the heading: may not start, but keeps going.
    s = _situation([[0.0, 0.0, 0.0]], _percept(_labels_with_ball(0.12, 0.26)))
    assert not dribble.precondition(s)[0]
    assert dribble.commitment(s)[0]


def test_approach_goes_round_a_ball_that_is_in_the_way():
    approach = _make(Approach)
    # The robot between ball and goal, facing the ball: it must pass beside it.
    s = _situation([[0.3, 0.0, math.pi]], _percept(_labels_with_ball(0.0, 0.2)))
    assert approach.precondition(s)[0]
    target, arrived = approach.targets(s)
    ball = s.ball.position[0]
    assert abs(target[0, 1] - ball[1]) >= CFG.approach_clearance
    assert not arrived[0]
    # Behind the ball on the goal line: the approach point itself.
    s = _situation([[-0.3, 0.0, 0.0]], _percept(_labels_with_ball(0.0, 0.3)))
    target, _ = approach.targets(s)
    np.testing.assert_allclose(
        target[0], [s.ball.position[0, 0] - CFG.approach_offset, 0.0], atol=0.02
    )


def test_approach_faces_the_ball_at_the_point_and_forgets_an_old_ball():
    approach = _make(Approach)
    # At the approach point, the ball 0.14 m ahead-left: turn on the spot to the left.
    s = _situation([[0.0, 0.0, -0.05]], _percept(_labels_with_ball(0.05, CFG.approach_offset)))
    _, arrived = approach.targets(s)
    assert arrived[0]
    speeds = approach.act(s)
    assert speeds[0, 1] > 0 > speeds[0, 0]
    memory = BallMemory(KHEPERA, CFG.ball_diameter)
    _situation([[0, 0, 0]], _percept(_labels_with_ball(0.0, 0.3)), memory=memory)
    old = _situation([[0, 0, 0]], _percept(_empty()), time=CFG.ball_memory + 0.1, memory=memory)
    assert not approach.precondition(old)[0]
    recent = _situation([[0, 0, 0]], _percept(_empty()), time=CFG.ball_memory - 0.1, memory=memory)
    assert approach.commitment(recent)[0]


def test_approach_looks_for_a_ball_lost_while_turning_not_while_driving():
    looking = replace(CFG, look_speed=0.02)
    for config, speed, looks in ((looking, 0.0, True), (looking, 0.1, False), (CFG, 0.0, False)):
        approach = Approach(config, KHEPERA, PITCH)
        memory = BallMemory(KHEPERA, CFG.ball_diameter)
        _situation([[0, 0, 0]], _percept(_labels_with_ball(0.0, 0.3)), memory=memory)
        # Turned 1 rad to the right: the ball is believed 1 rad to the left, out of view.
        lost = _situation([[0, 0, -1.0]], _percept(_empty()), time=0.1, memory=memory, speed=speed)
        assert lost.ball.bearing[0] > 0.5 * KHEPERA.fov and not lost.ball.seen[0]
        approach.start(lost, np.array([True]))
        speeds = approach.act(lost)
        if looks:
            # On the spot, to the left, at the fastest turn facing a ball that far off allows.
            turn = min(CFG.turn_gain * lost.ball.bearing[0], CFG.max_turn_rate)
            np.testing.assert_allclose(speeds, wheel_speeds(np.zeros(1), np.array([turn]), KHEPERA))
        else:
            assert speeds[0].sum() > 0  # drives on towards the approach point
    # Once looking, the sense holds while the ball is out of view, whatever the bearing says.
    behind = _situation([[0, 0, 1.0]], _percept(_empty()), time=0.2, memory=memory, speed=0.0)
    approach = Approach(looking, KHEPERA, PITCH)
    approach.start(behind, np.array([True]))
    first = approach.act(behind)
    assert first[0, 0] > 0 > first[0, 1]  # the ball is to the right: turns right
    seen = _situation([[0, 0, 0]], _percept(_labels_with_ball(0.0, 0.3)), time=0.3, memory=memory)
    approach.act(seen)
    assert approach._sense[0] == 0.0


def test_search_always_may_start_never_holds_and_sweeps_then_drives():
    search = _make(Search)
    s = _situation([[0.3, 0.2, 0.0]], _percept(_empty()))
    assert search.precondition(s)[0] and not search.commitment(s)[0]
    search.start(s, np.array([True]))
    sweep = search.act(s)
    assert sweep[0, 0] == -sweep[0, 1] != 0
    sweep_time = CFG.search_sweep / CFG.search_turn_rate
    s = _situation([[0.3, 0.2, math.pi]], _percept(_empty()), time=sweep_time + 0.1)
    drive = search.act(s)
    assert drive[0].sum() > 0  # towards the centre spot, which is ahead


def test_arbiter_commits_and_yields_only_to_higher_behaviours():
    arbiter = Arbiter([_make(cls) for cls in (Avoid, Dribble, Approach, Search)])
    ahead = _percept(_labels_with_ball(0.0, 0.15))
    s = _situation([[0.0, 0.0, 0.0]], ahead)
    assert arbiter.choose(s).tolist() == [1]  # dribble
    # The ball drifts off the heading: dribble may not start now, but its commitment holds.
    drift = _situation([[0.0, 0.0, 0.0]], _percept(_labels_with_ball(0.2, 0.2)), time=0.05)
    assert not arbiter.behaviours[1].precondition(drift)[0]
    assert arbiter.choose(drift).tolist() == [1]
    # A wall ahead: avoid preempts, and keeps control for its time though the wall is gone.
    wall = np.zeros(8)
    wall[2] = 1000
    s = _situation([[0.0, 0.0, 0.0]], _percept(_empty()), proximity=wall, time=0.1)
    assert arbiter.choose(s).tolist() == [0]
    s = _situation([[0.0, 0.0, 0.0]], _percept(_empty()), time=0.3)
    assert arbiter.choose(s).tolist() == [0]
    s = _situation([[0.0, 0.0, 0.0]], _percept(_empty()), time=0.1 + CFG.avoid_time + 0.05)
    assert arbiter.choose(s).tolist() == [3]  # nothing believed: search
    with pytest.raises(InputError, match="at least one"):
        Arbiter([])


def test_player_runs_a_batch_and_checks_its_input():
    player = Player(KHEPERA, PITCH)
    obs = observation(2, placement=[[0, 0, 0], [-0.2, 0.1, 0.0]])
    percept = _percept(_labels_with_ball(0.0, 0.15), _empty())
    player.step(obs, percept)
    # A new sighting is believed once it is confirmed by the next frame.
    assert [BEHAVIOURS[k] for k in player.active] == ["search", "search"]
    request = player.step(observation(2, time=0.05), percept)
    assert request.wheel_speeds.shape == (2, 2)
    assert [BEHAVIOURS[k] for k in player.active] == ["dribble", "search"]
    with pytest.raises(InputError, match="1 frames for 2 robots"):
        player.step(obs, _percept(_empty()))
    with pytest.raises(InputError, match="BehaviourConfig"):
        Player(KHEPERA, PITCH, config={"turn_gain": 1})


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("turn_gain", -1.0, r"BehaviourConfig\.turn_gain must be > 0\.0; got -1\.0"),
        ("turn_gain", 0.0, r"BehaviourConfig\.turn_gain must be > 0\.0; got 0\.0"),
        ("ball_gate", -0.1, r"BehaviourConfig\.ball_gate must be >= 0\.0; got -0\.1"),
        ("cruise_speed", 1.5, r"must be <= 1\.0 \(a share of the top speed\); got 1\.5"),
        ("avoid_time", math.nan, "BehaviourConfig.avoid_time must be finite"),
        ("ball_memory", "3", "BehaviourConfig.ball_memory must be a number"),
    ],
)
def test_config_rejects_bad_values(field, value, match):
    with pytest.raises(InputError, match=match):
        BehaviourConfig(**{field: value})


#: The behaviours' narrowest ball on the K213: four pixels.
MIN_PIXELS = pixels_spanning(CFG.ball_min_width, KHEPERA.n_pixels, KHEPERA.fov)


def _gated_memory(**kw):
    defaults = dict(
        pitch_half=(0.525, 0.34),
        gate=CFG.ball_gate,
        confirm=CFG.ball_confirm,
        max_turn_rate=CFG.sighting_turn_rate,
        vanish_time=CFG.ball_vanish_time,
        mouth_half_width=0.15,
    )
    defaults.update(kw)
    return BallMemory(
        KHEPERA,
        CFG.ball_diameter,
        MIN_PIXELS,
        **defaults,
    )


def test_sightings_need_confirmation_a_steady_camera_and_the_pitch():
    memory = _gated_memory()
    pose, no = np.array([[0.0, 0.0, 0.0]]), np.array([False])
    ball = _percept(_labels_with_ball(0.0, 0.3))
    assert not memory.update(0.0, ball, pose, no).seen[0]  # one frame: not yet
    assert memory.update(0.05, ball, pose, no).seen[0]  # confirmed
    blurred = memory.update(0.1, ball, pose, no, turn_rate=np.array([3.0]))
    assert not blurred.seen[0]
    # Facing a side wall from near it: a 'ball' 0.3 m away would be beyond the wall.
    memory = _gated_memory()
    near_wall = np.array([[0.0, 0.2, math.pi / 2]])
    for t in (0.0, 0.05, 0.1):
        assert not memory.update(t, ball, near_wall, no).seen[0]
    # In the goal mouth a ball a little past the goal line is still a ball.
    memory = _gated_memory()
    at_mouth = np.array([[0.25, 0.0, 0.0]])
    for t in (0.0, 0.05):
        belief = memory.update(t, ball, at_mouth, no)
    assert belief.seen[0] and belief.position[0, 0] > 0.525


def test_narrow_runs_are_noise():
    labels = _empty()
    labels[30:33] = Label.BALL
    seen, _, _ = ball_in_view(
        _percept(labels),
        KHEPERA,
        RADIUS,
        np.array([np.nan]),
        MIN_PIXELS,
    )
    assert not seen[0]


def _believing_a_ball_ahead(distance: float):
    """A gated memory of a robot at the centre that has seen a ball ``distance`` ahead twice
    (at 0 and 0.05 s: confirmed); with the robot's pose and its ``placed`` flags (none)."""
    memory = _gated_memory()
    pose, no = np.array([[0.0, 0.0, 0.0]]), np.array([False])
    ball = _percept(_labels_with_ball(0.0, distance))
    memory.update(0.0, ball, pose, no)
    memory.update(0.05, ball, pose, no)
    return memory, pose, no


def test_a_ball_not_where_believed_is_forgotten():
    memory, pose, no = _believing_a_ball_ahead(0.3)
    t = 0.1
    while t < 0.1 + CFG.ball_vanish_time - 0.05:
        assert memory.update(t, _percept(_empty()), pose, no).known[0]
        t += 0.05
    t += 0.1
    assert not memory.update(t, _percept(_empty()), pose, no).known[0]


def test_a_pushed_ball_is_held_in_front():
    memory, _, no = _believing_a_ball_ahead(0.08)
    moved = np.array([[0.05, 0.0, 0.0]])
    belief = memory.update(0.1, _percept(_empty()), moved, no, touching=np.array([True]))
    reach = KHEPERA.body_radius + RADIUS
    np.testing.assert_allclose(belief.position[0], [0.05 + reach, 0.0])
    assert belief.age[0] == pytest.approx(0.05)


def test_push_line_turns_off_a_wall():
    # A ball against the side wall: pushing at the goal centre needs a point off the pitch.
    ball = np.array([[0.2, -0.32], [0.0, 0.0]])
    push = push_directions(ball, np.array([0.591, 0.0]), KHEPERA, PITCH, CFG)
    to_goal = np.array([0.591, 0.0]) - ball
    straight = to_goal / np.linalg.norm(to_goal, axis=1, keepdims=True)
    np.testing.assert_allclose(push[1], straight[1])
    assert push[0, 1] < straight[0, 1]  # turned towards the wall's direction
    behind = ball[0] - CFG.approach_offset * push[0]
    # Against the wall the tight margin applies (the body wall_margin clear of it).
    assert on_pitch(behind, KHEPERA.body_radius + CFG.wall_margin, PITCH)
    assert not on_pitch(behind, KHEPERA.body_radius + CFG.approach_tolerance, PITCH)


def test_avoid_waits_while_turning_on_the_spot():
    wall = np.zeros(8)
    wall[2] = 1000
    s = _situation([[0.0, 0.0, 0.0]], _percept(_empty()), proximity=wall, speed=0.0)
    assert not _make(Avoid).precondition(s)[0]


def test_goal_heading_error_is_small_on_true_labels_and_sees_a_turn():
    from linescan.world import render

    poses = np.array([[-0.2, 0.0, 0.0], [-0.1, 0.03, -0.04], [0.1, 0.0, math.pi]])
    labels = Percept.from_labels(render(poses, None, noiseless=True).labels)
    error = goal_heading_error(labels, poses, KHEPERA, PITCH, CFG.goal_trust)
    assert np.all(np.abs(error) < 0.01)
    turned = poses.copy()
    turned[:, 2] += 0.05
    np.testing.assert_allclose(
        goal_heading_error(labels, turned, KHEPERA, PITCH, CFG.goal_trust), 0.05, atol=0.01
    )


def test_push_line_against_the_end_wall_it_is_pushed_from_runs_along_it():
    # The ball by the own end wall: no point approach_offset behind it fits; the least turn
    # whose tight point (touching plus push_gap) fits is 64° off +x, mostly along the wall.
    from linescan.behaviour.situation import contact_gap

    ball = np.array([[-0.458, 0.159]])
    push = push_directions(ball, np.array([0.591, 0.0]), KHEPERA, PITCH, CFG)
    assert push[0, 0] == pytest.approx(0.4443, abs=1e-4)
    tight = ball[0] - contact_gap(KHEPERA, CFG) * push[0]
    assert on_pitch(tight, KHEPERA.body_radius + CFG.wall_margin, PITCH)
    assert off_pitch(np.array([0.0, 0.0]), 0.05, PITCH) == 0.0
    assert off_pitch(np.array([0.6, 0.0]), 0.0, PITCH) == pytest.approx(0.075)


def test_a_cut_ball_is_not_placed_beyond_the_wall():
    # Facing the side wall from 0.1 m: a ball cut by the border, whose width alone would put
    # it beyond the wall, is placed on the pitch instead of being refused.
    memory = _gated_memory()
    pose, no = np.array([[0.0, 0.24, math.pi / 2]]), np.array([False])
    labels = _empty()
    labels[40:] = Label.BALL
    for t in (0.0, 0.05):
        belief = memory.update(t, _percept(labels), pose, no)
    assert belief.seen[0]
    assert belief.position[0, 1] < 0.34


def test_blurred_frames_do_not_make_a_ball_vanish():
    memory, pose, no = _believing_a_ball_ahead(0.3)
    fast = np.array([2 * CFG.sighting_turn_rate])
    for t in np.arange(0.1, 0.1 + 2 * CFG.ball_vanish_time, 0.05):
        belief = memory.update(float(t), _percept(_empty()), pose, no, turn_rate=fast)
    assert belief.known[0]


def test_the_camera_thresholds_are_angles_that_keep_the_k213_pixels() -> None:
    from linescan.cameras import K213, TSL1401, TSL3301

    cfg = DEFAULT_BEHAVIOUR
    assert cfg.ball_min_width == pytest.approx(math.radians(2.25))  # four K213 pixels
    assert cfg.avoid_robot_width == pytest.approx(math.radians(7.875))  # fourteen
    assert cfg.avoid_cone == pytest.approx(math.radians(9.0))  # the K213's middle half
    found = {
        c.n_pixels: (
            pixels_spanning(cfg.ball_min_width, c.n_pixels, c.fov),
            pixels_spanning(cfg.avoid_robot_width, c.n_pixels, c.fov),
            middle_pixels(cfg.avoid_cone, c.n_pixels, c.fov),
        )
        for c in (K213, TSL1401, TSL3301)
    }
    assert found == {
        64: (4, 14, slice(16, 48)),
        128: (6, 19, slice(43, 85)),
        102: (6, 21, slice(28, 74)),
    }
    # never fewer than one pixel, and a cone wider than the view is the whole image
    assert pixels_spanning(0.0, 64, K213.fov) == 1
    assert middle_pixels(math.pi, 64, K213.fov) == slice(0, 64)


# --- wall play, the own-goal guard and defending: each behaviour's choice on built situations


def _seeing_ball(pose, bearing: float, distance: float, proximity=None, time=0.0, speed=0.1):
    """The situation of one robot at ``pose`` that sees a ball at ``bearing`` and ``distance``."""
    return _situation(
        [pose], _percept(_labels_with_ball(bearing, distance)), proximity, time, speed=speed
    )


def test_ball_zones_name_wall_corner_mouth_and_open():
    from linescan.behaviour.situation import ZONES, ball_zones

    ball = np.array(
        [
            [0.0, 0.0],
            [0.1, -0.30],
            [0.47, 0.285],
            [0.49, 0.2],
            [0.46, 0.08],
            [-0.47, -0.28],
            [0.0, 0.25],
        ]
    )
    zones = ball_zones(ball, np.ones(7, dtype=bool), PITCH, CFG)
    assert [ZONES[z] for z in zones] == [
        "open",
        "wall",
        "corner",
        "corner",
        "mouth",
        "corner",
        "open",
    ]
    unknown = ball_zones(ball, np.zeros(7, dtype=bool), PITCH, CFG)
    assert unknown.tolist() == [0] * 7


def test_a_ball_in_the_mouth_is_pushed_straight_in_from_where_it_lies():
    # Deep and off-centre: the old aim (a ball diameter behind the goal centre) turned the
    # line 30° sideways; straight in is at the goal's back level with the ball.
    ball = np.array([[0.48, 0.10], [0.48, -0.13]])
    push = push_directions(ball, np.array([0.591, 0.0]), KHEPERA, PITCH, CFG)
    np.testing.assert_allclose(push[0], [1.0, 0.0], atol=1e-9)
    inside = 0.5 * PITCH.goal_width - RADIUS  # 0.117: the aim stays inside the posts
    expected = np.array([0.591 - 0.48, -inside + 0.13])
    np.testing.assert_allclose(push[1], expected / np.linalg.norm(expected))


def test_a_ball_against_a_side_wall_or_in_a_corner_is_pushed_along_the_wall():
    from linescan.behaviour.situation import approach_targets, contact_gap

    # Against the side wall: along it (the full offset would fit only turned 60° into it, and
    # the robot pinned itself there). In the corner: 13° off the end wall, towards the mouth,
    # so that the ball slides out along it.
    ball = np.array([[0.1, -0.305], [0.475, 0.29]])
    push = push_directions(ball, np.array([0.591, 0.0]), KHEPERA, PITCH, CFG)
    angle = np.degrees(np.arctan2(push[:, 1], push[:, 0]))
    np.testing.assert_allclose(angle, [1.85, -13.20], atol=0.01)
    pose = np.zeros((2, 3))
    target, arrived = approach_targets(pose, ball, push, CFG, KHEPERA, PITCH)
    # As far behind on the line as fits the wall margin: 0.100 and 0.080 m.
    np.testing.assert_allclose(np.linalg.norm(ball - target, axis=1), [0.1003, 0.0804], atol=1e-4)
    assert contact_gap(KHEPERA, CFG) == pytest.approx(0.0705)
    assert on_pitch(target, KHEPERA.body_radius + CFG.wall_margin, PITCH).all()
    assert not arrived.any()


def test_own_goal_guard_is_the_line_through_the_ball_into_the_defended_mouth():
    from linescan.behaviour.situation import own_goal_ahead

    robot = np.array([[0.0, 0.0], [0.0, 0.0], [-0.3, 0.0], [-0.3, 0.3]])
    ball = np.array([[-0.2, 0.0], [0.2, 0.0], [-0.4, 0.3], [-0.4, 0.25]])
    known = np.ones(4, dtype=bool)
    # Into the mouth; away from it; towards the corner; on to y = 0.1875 beside the mouth.
    assert own_goal_ahead(robot, ball, known, PITCH, CFG).tolist() == [True, False, False, False]
    assert not own_goal_ahead(robot, ball, np.zeros(4, dtype=bool), PITCH, CFG).any()


def test_dribble_does_not_push_while_the_own_goal_is_ahead():
    s = _seeing_ball([0.0, 0.0, 0.0], 0.0, 0.15)
    dribble = _make(Dribble)
    assert dribble.precondition(s)[0] and dribble.commitment(s)[0]
    guarded = replace(s, own_goal_ahead=np.array([True]))
    assert not dribble.precondition(guarded)[0]
    assert not dribble.commitment(guarded)[0]


def test_mouth_push_starts_behind_a_ball_in_the_mouth_and_holds_for_its_time():
    from linescan.behaviour.situation import ZONES
    from linescan.behaviour.wallplay import Mouth

    s = _seeing_ball([0.33, 0.08, 0.0], 0.0, 0.13)
    assert ZONES[s.zone[0]] == "mouth"
    mouth = _make(Mouth)
    assert mouth.precondition(s)[0]
    open_ball = _seeing_ball([0.0, 0.08, 0.0], 0.0, 0.13)
    assert not mouth.precondition(open_ball)[0]
    mouth.start(s, np.array([True]))
    later = _seeing_ball([0.33, 0.08, 0.0], 0.0, 0.13, time=CFG.mouth_time - 0.05)
    assert mouth.commitment(later)[0]
    done = _seeing_ball([0.33, 0.08, 0.0], 0.0, 0.13, time=CFG.mouth_time + 0.05)
    assert not mouth.commitment(done)[0]
    speeds = mouth.act(s)
    assert speeds[0].sum() > 0  # forward, through the ball


def test_back_out_when_wedged_between_ball_and_wall():
    from linescan.behaviour.wallplay import BackOut

    # In the corner at (0.49, −0.28) facing up the pitch; the ball between it and the open.
    pose = [0.49, -0.28, 2.0]
    s = _seeing_ball(pose, 0.15, 0.09)
    assert s.wedged[0]
    back = _make(BackOut)
    assert back.precondition(s)[0]
    speeds = back.act(s)
    # Out towards the approach target, on the open side of the ball: ahead-left, forwards.
    np.testing.assert_allclose(s.approach_target[0], [0.414, -0.2725], atol=1e-3)
    assert speeds[0].sum() > 0
    assert speeds[0, 1] > speeds[0, 0]
    facing_wall = replace(s, pose=np.array([[0.49, -0.28, 2.0 - math.pi]]))
    speeds = back.act(facing_wall)
    assert speeds[0].sum() < 0  # the target behind: backwards
    assert speeds[0, 1] > speeds[0, 0]  # the rear turned towards it
    rear = np.zeros(8)
    rear[6] = 1000  # a rear sensor reads a wall: nothing to back into
    blocked = _seeing_ball(pose, 0.15, 0.09, proximity=rear)
    assert not back.precondition(blocked)[0]
    free = _seeing_ball([0.0, 0.0, 2.0], 0.15, 0.09)
    assert not free.wedged[0]


def test_wall_push_holds_the_push_line_along_the_wall():
    from linescan.behaviour.situation import ZONES
    from linescan.behaviour.wallplay import WallPush

    s = _seeing_ball([-0.05, -0.300, 0.0], -0.03, 0.15)
    assert ZONES[s.zone[0]] == "wall"
    wall = _make(WallPush)
    assert wall.precondition(s)[0]
    speeds = wall.act(s)
    # Off the ball (bearing −0.03) by wall_lean away from the wall on its right: a left turn.
    assert speeds[0, 1] > speeds[0, 0]
    left, right = speeds[0]
    turn = (right - left) / KHEPERA.wheel_base
    assert turn == pytest.approx(CFG.turn_gain * (s.ball.bearing[0] + CFG.wall_lean), rel=1e-6)
    open_ball = _seeing_ball([-0.05, 0.0, 0.0], -0.03, 0.15)
    assert not wall.precondition(open_ball)[0]
    assert not wall.precondition(replace(s, own_goal_ahead=np.array([True])))[0]


def test_defend_goes_between_ball_and_own_goal_when_the_opponent_is_nearer():
    from linescan.behaviour.wallplay import Defend

    s = _seeing_ball([0.0, 0.0, math.pi], 0.0, 0.3)  # ball at (−0.3, 0)
    defend = _make(Defend)
    assert not defend.precondition(s)[0]  # no opponent seen
    nearer = replace(s, opponent=np.array([[-0.4, 0.05]]), opponent_age=np.array([0.2]))
    assert defend.precondition(nearer)[0]
    point, arrived = defend.targets(nearer)
    believed = nearer.ball.position[0]
    np.testing.assert_allclose(point[0], [believed[0] - CFG.defend_offset, 0.0], atol=1e-9)
    assert not arrived[0]
    old = replace(nearer, opponent_age=np.array([CFG.opponent_memory + 0.1]))
    assert not defend.precondition(old)[0]
    farther = replace(s, opponent=np.array([[0.2, 0.3]]), opponent_age=np.array([0.0]))
    assert not defend.commitment(farther)[0]


def test_an_opponent_is_placed_from_its_width_and_bearing():
    from linescan.behaviour.situation import opponent_sightings

    labels = _empty()
    labels[24:40] = Label.ROBOT  # 16 pixels in the middle: about 9°
    got = opponent_sightings(_percept(labels, _empty()), np.zeros((2, 3)), KHEPERA)
    assert np.isnan(got[1]).all()
    assert abs(got[0, 1]) < 0.01
    assert 0.3 < got[0, 0] < 0.4  # a 0.0275 m body spanning ~9° is ~0.35 m away


def test_a_goal_seen_whole_fixes_the_position():
    from linescan.modeling.landmarks import goal_position_fix
    from linescan.world import render

    poses = np.array([[-0.2, 0.0, 0.0], [-0.1, 0.03, -0.04], [0.1, 0.0, math.pi], [0.0, 0.2, -0.2]])
    labels = Percept.from_labels(render(poses, None, noiseless=True).labels)
    fix = goal_position_fix(labels, poses, KHEPERA, PITCH, CFG.goal_trust)
    # Within 2.5 cm at 0.6–0.7 m from the goal (pixel quantisation); none without a whole goal.
    np.testing.assert_allclose(fix[:3], poses[:3, :2], atol=0.025)
    assert np.isnan(fix[3]).all()
    assert np.isnan(goal_position_fix(_percept(_empty()), poses[:1], KHEPERA, PITCH, 0.6)).all()


def test_avoid_takes_no_wall_for_an_obstacle_while_playing_a_ball_by_the_wall():
    wall = np.zeros(8)
    wall[1] = 900  # front-left reads the wall
    by_wall = _seeing_ball([-0.05, -0.300, 0.0], -0.03, 0.15, proximity=wall)
    assert by_wall.front_obstacle[0]
    assert not _make(Avoid).precondition(by_wall)[0]
    far = replace(by_wall, ball=replace(by_wall.ball, distance=np.array([0.35])))
    assert _make(Avoid).precondition(far)[0]  # beyond wall_play_distance: avoided
    in_open = _seeing_ball([-0.05, 0.0, 0.0], -0.03, 0.15, proximity=wall)
    assert _make(Avoid).precondition(in_open)[0]


def test_the_player_remembers_an_opponent_for_opponent_memory():
    player = Player(KHEPERA, PITCH)
    labels = _empty()
    labels[24:40] = Label.ROBOT
    placed = observation(1, placement=[[0.0, 0.0, 0.0]])
    player.step(placed, _percept(labels))
    seen = player.situation.opponent[0].copy()
    assert 0.3 < seen[0] < 0.4 and player.situation.opponent_age[0] == 0.0
    player.step(observation(1, time=0.5), _percept(_empty()))
    np.testing.assert_array_equal(player.situation.opponent[0], seen)
    assert player.situation.opponent_age[0] == pytest.approx(0.5)
    fresh = Player(KHEPERA, PITCH)
    fresh.step(placed, _percept(_empty()))
    assert np.isnan(fresh.situation.opponent).all()
    assert fresh.situation.opponent_age[0] == np.inf
