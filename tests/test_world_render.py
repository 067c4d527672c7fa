"""The image chain: shading, ball texture, motion blur, gain, noise, ground truth, inputs."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from linescan.errors import InputError
from linescan.labels import Label
from linescan.optics import pixel_angles
from linescan.world import (
    DEFAULT_WORLD,
    Rendering,
    camera_position,
    fixed_pattern,
    illumination,
    render,
    sample_ball_positions,
    sample_robot_poses,
    surface_term,
    trace,
)

OFFSET = 0.013
SLICE_R = math.sqrt(0.033**2 - 0.007**2)
SIGMA = 4 / 255


def expected_gain(radiance: np.ndarray) -> np.ndarray:
    return np.clip(np.sqrt(0.80 / radiance.mean(axis=1)), 0.8, 1.25)


# --- shading ----------------------------------------------------------------------------------


def test_illumination_formula() -> None:
    d = np.array([0.0, 0.1, 0.35, 0.8])
    np.testing.assert_allclose(illumination(d), 0.45 + 0.55 * np.exp(-d / 0.35))
    assert illumination(0.0) == pytest.approx(1.0)
    assert np.all(np.diff(illumination(d)) < 0)  # nearer is brighter


def test_surface_term_per_class() -> None:
    labels = np.array([Label.WALL, Label.BALL, Label.GOAL, Label.ROBOT])
    np.testing.assert_allclose(surface_term(labels, np.full(4, 0.5)), [0.925, 0.775, 0.925, 0.925])


def test_noiseless_radiance_is_rho_s_e() -> None:
    pose = np.array([[0.0, 0.0, 0.0], [0.2, -0.1, 2.0]])
    ball = np.array([[0.3, 0.02], [0.0, 0.0]])
    out = render(pose, ball, opponent_pose=[[np.nan] * 3, [0.0, 0.15, 0.0]], noiseless=True)
    geo = trace(pose, ball, opponent_pose=[[np.nan] * 3, [0.0, 0.15, 0.0]])
    rho = np.array([0.90, 0.75, 0.10, 0.35])[geo.labels]
    expected = rho * surface_term(geo.labels, geo.cos_incidence) * illumination(geo.distance)
    np.testing.assert_allclose(out.radiance, expected)
    np.testing.assert_array_equal(out.labels, geo.labels)
    np.testing.assert_allclose(out.gain, expected_gain(expected))
    levels = np.clip(np.rint(255 * out.gain[:, None] * expected), 0, 255)
    np.testing.assert_array_equal(out.scanlines, levels)


@pytest.mark.parametrize("distance", [0.1, 0.3, 0.8])
def test_ball_grey_level_mean_and_std_follow_the_formulas(distance: float) -> None:
    # The same scene rendered in 3,000 frames of fresh noise: every ball pixel's grey level has
    # the mean 255·g·I·(1 + 0.02 m) and the std 255·sqrt((g·I·fpn·0.10)² + σ²) the spec gives.
    n = 3000
    robot = np.array([-0.4, 0.0, 0.0])
    out = render(np.tile(robot, (n, 1)), [-0.4 + OFFSET + distance, 0.0], rng=7, camera_seed=3)
    phi = pixel_angles(DEFAULT_WORLD.camera)
    ball = out.labels[0] == Label.BALL
    assert np.all(out.labels == out.labels[0])
    root = np.sqrt(SLICE_R**2 - (distance * np.sin(phi[ball])) ** 2)
    hit_distance = distance * np.cos(phi[ball]) - root
    cos_alpha = root / 0.033
    radiance = 0.75 * (0.55 + 0.45 * cos_alpha) * (0.45 + 0.55 * np.exp(-hit_distance / 0.35))
    fpn = fixed_pattern(3)[ball]
    scale = 255 * out.gain[:, None] * fpn  # (n, ball pixels): grey level per unit radiance
    values = out.scanlines[:, ball].astype(float)
    # Mean: within 3 standard errors per pixel (plus the rounding's ± 0.5 bias bound).
    predicted_std = np.sqrt((scale * radiance * 0.10) ** 2 + (255 * SIGMA) ** 2 + 1 / 12)
    residual = values - scale * radiance
    stderr = predicted_std.mean(axis=0) / math.sqrt(n)
    assert np.all(np.abs(residual.mean(axis=0)) < 3 * stderr + 0.1)
    # Std: within 8 % per pixel.
    ratio = residual.std(axis=0) / predicted_std.mean(axis=0)
    assert np.all(np.abs(ratio - 1) < 0.08), ratio
    # And the scene-level figures the recognisers use: the ball region's grey mean and std.
    region_mean = values.mean(axis=1) / 255
    np.testing.assert_allclose(
        region_mean.mean(), (scale * radiance).mean() / 255, rtol=0.01, atol=0.005
    )


def test_nearer_ball_is_brighter() -> None:
    means = []
    for distance in (0.1, 0.3, 0.8):
        out = render([-0.4, 0.0, 0.0], [-0.4 + OFFSET + distance, 0.0], noiseless=True)
        ball = out.labels[0] == Label.BALL
        means.append(out.radiance[0, ball].mean())
    assert means[0] > means[1] > means[2]


# --- the sensor -------------------------------------------------------------------------------


def test_gain_clips_high_facing_the_black_goal() -> None:
    out = render([0.3, 0.0, 0.0], noiseless=True)  # nearly all goal: mean(I) small
    assert out.radiance.mean() < 0.8 / 1.25**2
    assert out.gain[0] == pytest.approx(1.25)


def test_gain_between_the_clips_follows_the_formula() -> None:
    out = render([0.0, 0.0, math.pi / 2], noiseless=True)  # the side wall
    assert 0.8 < out.gain[0] < 1.25
    assert out.gain[0] == pytest.approx(math.sqrt(0.8 / out.radiance[0].mean()))


def test_gain_clips_low() -> None:
    dim = replace(DEFAULT_WORLD, sensor=replace(DEFAULT_WORLD.sensor, target_mean=0.2))
    out = render([0.0, 0.0, math.pi / 2], noiseless=True, world=dim)
    assert out.gain[0] == pytest.approx(0.8)


def test_gain_is_computed_on_the_textured_radiance() -> None:
    out = render(np.tile([0.0, 0.0, 0.0], (200, 1)), [0.12, 0.0], rng=1)
    clean = render([0.0, 0.0, 0.0], [0.12, 0.0], noiseless=True)
    assert np.std(out.gain) > 0  # the texture moves mean(I) frame to frame
    assert abs(np.mean(out.gain) - clean.gain[0]) < 0.01


def test_fixed_pattern_is_fixed_per_camera() -> None:
    np.testing.assert_array_equal(fixed_pattern(5), fixed_pattern(5))
    assert not np.array_equal(fixed_pattern(5), fixed_pattern(6))
    assert np.std(fixed_pattern(5)) == pytest.approx(0.02, rel=0.3)
    # Averaged over many frames of the same wall, each pixel shows its own fixed gain.
    n = 4000
    out = render(np.tile([0.0, 0.0, math.pi / 2], (n, 1)), rng=2, camera_seed=5)
    ratio = out.scanlines.mean(axis=0) / (255 * out.gain.mean() * out.radiance[0])
    np.testing.assert_allclose(ratio, fixed_pattern(5), atol=0.004)


@pytest.mark.parametrize("seed", [0, 1, 2, 7])
def test_read_noise_is_not_the_fixed_pattern(seed: int) -> None:
    # With the frame seed equal to the camera seed (both 0 by default) the read-noise draws must
    # not repeat the pattern's m_i: one frame of a plain wall, its noise against m_i.
    pose = [0.0, 0.0, math.pi / 2]
    out = render(pose, rng=seed, camera_seed=seed)
    clean = render(pose, noiseless=True)
    pattern = fixed_pattern(seed)
    noise = out.scanlines[0] / 255 - clean.gain[0] * clean.radiance[0] * pattern
    assert abs(np.corrcoef(noise, pattern)[0, 1]) < 0.6  # was 0.997 with one shared stream
    assert not np.allclose(pattern, 1 + 0.02 * np.random.default_rng(seed).standard_normal(64))


@pytest.mark.parametrize("camera_seed", [-3, 1.5, True, "0", None])
def test_camera_seed_is_checked_up_front(camera_seed: object) -> None:
    with pytest.raises(InputError, match="camera_seed"):
        render([0.0, 0.0, 0.0], camera_seed=camera_seed)
    with pytest.raises(InputError, match="camera_seed"):
        render([0.0, 0.0, 0.0], camera_seed=camera_seed, noiseless=True)
    with pytest.raises(InputError, match="camera_seed"):
        fixed_pattern(camera_seed)


def test_read_noise_on_a_wall() -> None:
    n = 4000
    out = render(np.tile([0.0, 0.0, math.pi / 2], (n, 1)), rng=3)
    std = out.scanlines.astype(float).std(axis=0)
    np.testing.assert_allclose(std, math.sqrt(4.0**2 + 1 / 12), rtol=0.08)


def test_noiseless_drops_texture_pattern_and_read_noise() -> None:
    a = render([0.0, 0.0, 0.0], [0.3, 0.02], noiseless=True, rng=1, camera_seed=1)
    b = render([0.0, 0.0, 0.0], [0.3, 0.02], noiseless=True, rng=2, camera_seed=2)
    np.testing.assert_array_equal(a.scanlines, b.scanlines)
    np.testing.assert_array_equal(
        a.scanlines, np.clip(np.rint(255 * a.gain[:, None] * a.radiance), 0, 255)
    )
    noisy = render([0.0, 0.0, 0.0], [0.3, 0.02], rng=1)
    assert not np.array_equal(noisy.scanlines, a.scanlines)
    assert a.noiseless and not noisy.noiseless


# --- determinism ------------------------------------------------------------------------------


def _mixed_batch(n: int = 300, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    poses = sample_robot_poses(n, rng)
    balls = sample_ball_positions(n, rng, avoid=poses)
    balls[rng.random(n) < 0.25] = np.nan
    omega = np.where(rng.random(n) < 0.4, rng.uniform(-4, 4, n), 0.0)
    return poses, balls, omega


def test_same_seed_same_bytes_different_seed_different() -> None:
    poses, balls, omega = _mixed_batch()
    a = render(poses, balls, turn_rate=omega, rng=11)
    b = render(poses, balls, turn_rate=omega, rng=11)
    c = render(poses, balls, turn_rate=omega, rng=12)
    assert a.scanlines.tobytes() == b.scanlines.tobytes()
    assert a.scanlines.tobytes() != c.scanlines.tobytes()
    assert a.seed == 11 and c.seed == 12
    np.testing.assert_array_equal(a.labels, c.labels)  # the noise does not move the truth


def test_default_rng_is_seed_zero_and_generators_are_used() -> None:
    assert render([0.0, 0.0, 0.0]).seed == 0
    np.testing.assert_array_equal(
        render([0.0, 0.0, 0.0]).scanlines, render([0.0, 0.0, 0.0], rng=0).scanlines
    )
    gen_out = render([0.0, 0.0, 0.0], rng=np.random.default_rng(0))
    assert gen_out.seed is None
    np.testing.assert_array_equal(gen_out.scanlines, render([0.0, 0.0, 0.0], rng=0).scanlines)


# --- motion blur ------------------------------------------------------------------------------


def _transition_pixels(radiance: np.ndarray, low: float, high: float) -> int:
    return int(np.count_nonzero((radiance > low) & (radiance < high)))


def test_turning_widens_edges() -> None:
    # Facing the goal from 0.6 m: wall | goal | wall, two sharp steps when still.
    pose = [-0.1, 0.0, 0.0]
    still = render(pose, noiseless=True)
    turning = render(pose, turn_rate=4.0, noiseless=True)
    np.testing.assert_array_equal(turning.labels, still.labels)  # labels at mid-exposure
    goal_level = still.radiance[0][still.labels[0] == Label.GOAL].max()
    wall_level = still.radiance[0][still.labels[0] == Label.WALL].min()
    assert _transition_pixels(still.radiance, goal_level + 0.02, wall_level - 0.02) == 0
    # A box of |ω|·20 ms = 0.08 rad ≈ 8 pixels: each step becomes a ramp of ~7 pixels.
    ramp = _transition_pixels(turning.radiance, goal_level + 0.02, wall_level - 0.02)
    assert 10 <= ramp <= 16


def test_zero_turn_rate_changes_nothing() -> None:
    poses, balls, _ = _mixed_batch(50)
    a = render(poses, balls, rng=4)
    b = render(poses, balls, turn_rate=np.zeros(50), rng=4)
    c = render(poses, balls, turn_rate=0.0, rng=4)
    assert a.scanlines.tobytes() == b.scanlines.tobytes() == c.scanlines.tobytes()


def test_blur_direction_does_not_matter() -> None:
    left = render([0.0, 0.0, 0.0], [0.3, 0.05], turn_rate=3.0, noiseless=True)
    right = render([0.0, 0.0, 0.0], [0.3, 0.05], turn_rate=-3.0, noiseless=True)
    np.testing.assert_allclose(left.radiance, right.radiance)


def test_blur_matches_supersampling_over_the_exposure() -> None:
    # Brute force: average the radiance of 801 rays per pixel swept over |ω|·20 ms.
    rng = np.random.default_rng(5)
    poses = sample_robot_poses(12, rng)
    balls = sample_ball_positions(12, rng, avoid=poses)
    omega = rng.uniform(1.0, 6.0, 12)
    out = render(poses, balls, turn_rate=omega, noiseless=True)
    phi = pixel_angles(DEFAULT_WORLD.camera)
    sweep = np.linspace(-0.5, 0.5, 801)
    for i in range(12):
        angles = phi[None, :] + (sweep * omega[i] * 0.020)[:, None]  # (801, 64)
        geo = trace(np.tile(poses[i], (801, 1)), balls[i], angles=angles)
        rho = DEFAULT_WORLD.reflectance[geo.labels]
        rad = rho * surface_term(geo.labels, geo.cos_incidence) * illumination(geo.distance)
        brute = rad.mean(axis=0)
        diff = np.abs(out.radiance[i] - brute)
        # The renderer holds radiance constant over each pixel's cell: an edge lands up to half
        # a cell off, an error of (step ≤ 0.6) · (half a cell) / (box width).
        box = omega[i] * 0.020
        assert diff.mean() < 0.006, (i, diff.mean())
        assert diff.max() < 0.6 * 0.5 * 0.0102 / box + 0.005, (i, diff.max())


def test_blur_at_the_turn_rate_bound_matches_supersampling() -> None:
    # At |ω| = 45 rad/s the box is 0.9 rad wide, reaching 0.76 rad beyond the heading: the
    # guard rays still cover it and no window end comes near tan's pole.
    rng = np.random.default_rng(6)
    poses = sample_robot_poses(4, rng)
    balls = sample_ball_positions(4, rng, avoid=poses)
    omega = np.array([45.0, -45.0, 44.0, -30.0])
    out = render(poses, balls, turn_rate=omega, noiseless=True)
    sweep = np.linspace(-0.5, 0.5, 2001)
    for i in range(4):
        angles = pixel_angles(DEFAULT_WORLD.camera)[None, :] + (sweep * omega[i] * 0.020)[:, None]
        geo = trace(np.tile(poses[i], (len(sweep), 1)), balls[i], angles=angles)
        rho = DEFAULT_WORLD.reflectance[geo.labels]
        brute = rho * surface_term(geo.labels, geo.cos_incidence) * illumination(geo.distance)
        assert np.abs(out.radiance[i] - brute.mean(axis=0)).max() < 0.01, i


def test_turns_faster_than_the_blur_bound_are_refused() -> None:
    render([0.0, 0.0, 0.0], turn_rate=45.0)
    for omega in (45.5, -60.0, [0.0, 1e3]):
        with pytest.raises(InputError, match="max_blur_turn_rate"):
            render([[0.0, 0.0, 0.0]] * 2, turn_rate=omega)
    # A bound the blur cannot honour (windows reaching past tan's pole) is refused too.
    wild = replace(DEFAULT_WORLD, camera=replace(DEFAULT_WORLD.camera, max_blur_turn_rate=200.0))
    with pytest.raises(InputError, match="max_blur_turn_rate"):
        render([0.0, 0.0, 0.0], world=wild)


def test_ball_may_lie_in_a_goal_or_across_its_mouth() -> None:
    r = 0.033
    post_gap = r + 1e-6  # centre just over r from the post's edge (0.525, 0.15)
    for ball in (
        [0.56, 0.0],  # in the box, clear of its walls
        [0.525, 0.15 - r],  # across the mouth, touching the line of the post
        [0.525 - post_gap * math.cos(1.0), 0.15 - post_gap * math.sin(1.0)],  # by the post
        [0.525 + 0.07 - r, -0.15 + r],  # in a back corner of the box
    ):
        pose = [0.3, 0.0, math.atan2(ball[1], ball[0] - 0.3)]  # facing the ball
        out = render(pose, ball, noiseless=True)
        assert np.any(out.labels == Label.BALL), ball


# Robots where they may drive beyond the playing area: in a goal box facing its back, against
# the back facing a side, facing out, in the box's corner, across the mouth both ways.
IN_THE_BOX = np.array(
    [
        [0.56, 0.0, 0.0],
        [0.5675, 0.0, math.pi / 2],
        [0.5675, 0.05, math.pi],
        [-0.5675, 0.1225, -2.5],
        [0.53, -0.1, math.pi - 0.4],
        [-0.52, 0.06, -0.2],
    ]
)


@pytest.mark.parametrize("turn_rate", [0.0, 8.0])
def test_a_camera_in_a_goal_box_renders_what_it_traces(turn_rate: float) -> None:
    n = len(IN_THE_BOX)
    ball = np.full((n, 2), np.nan)
    ball[0] = [0.56 + 0.0275 + 0.001 - 0.033, 0.12 - 0.033]  # beside it in the box
    ball[2] = [0.3, 0.05]  # out on the field ahead of it
    out = render(IN_THE_BOX, ball, turn_rate=turn_rate, rng=3)
    geometry = trace(IN_THE_BOX, ball)
    np.testing.assert_array_equal(out.labels, geometry.labels)
    np.testing.assert_array_equal(out.distance, geometry.distance)
    assert np.all(np.isfinite(out.radiance)) and np.all(out.radiance > 0.0)
    assert np.all(np.isfinite(out.gain))
    # Facing the back wall from 7.5 mm: all goal, so dark that the gain clips high.
    assert np.all(out.labels[0] == Label.GOAL) and out.gain[0] == DEFAULT_WORLD.sensor.gain_max
    # Facing out of the box: the far goal in the middle, walls either side, the ball seen.
    assert np.any(out.labels[2] == Label.BALL) and out.goal_extent[2, 0] > 0
    assert np.any(out.labels[4] == Label.WALL) and np.any(out.labels[4] == Label.GOAL)
    again = render(IN_THE_BOX, ball, turn_rate=turn_rate, rng=3)
    assert again.scanlines.tobytes() == out.scanlines.tobytes()


def test_a_robot_body_across_a_wall_is_refused_but_across_the_mouth_is_not() -> None:
    render([0.525, 0.0, 0.0])  # half through the mouth
    render([0.3, 0.0, 0.0], opponent_pose=[0.56, 0.1, 1.0])  # an opponent in the goal box
    with pytest.raises(InputError, match="robot's body outside the field or across a wall"):
        render([0.525, 0.15, 0.0])  # on a post
    with pytest.raises(InputError, match="across a wall"):
        render([0.56, 0.13, 0.0])  # through the box's side
    with pytest.raises(InputError, match=r"opponent_pose of frame 0 .* across a wall"):
        render([0.3, 0.0, 0.0], opponent_pose=[0.58, 0.0, 1.0])  # through the box's back


def test_turning_brings_in_what_is_just_outside_the_view() -> None:
    # A dark opponent just beyond the left border: seen only through the blur's guard rays.
    pose = np.array([0.0, 0.0, 0.0])
    bearing = math.radians(18.0) + math.asin(0.0275 / 0.25) + 0.01
    centre = camera_position(pose) + 0.25 * np.array([math.cos(bearing), math.sin(bearing)])
    opponent = np.r_[centre, 0.0]
    still = render(pose, opponent_pose=opponent, noiseless=True)
    turning = render(pose, opponent_pose=opponent, turn_rate=6.0, noiseless=True)
    turning_alone = render(pose, turn_rate=6.0, noiseless=True)
    assert not np.any(still.labels == Label.ROBOT)
    assert turning.radiance[0, 0] < turning_alone.radiance[0, 0] - 0.05
    assert turning.radiance[0, 0] < still.radiance[0, 0] - 0.05


def test_batch_equals_frames_rendered_alone_when_noiseless() -> None:
    poses, balls, omega = _mixed_batch(40, seed=3)
    batch = render(poses, balls, turn_rate=omega, noiseless=True)
    for i in range(0, 40, 7):
        alone = render(poses[i], balls[i], turn_rate=omega[i], noiseless=True)
        np.testing.assert_allclose(alone.radiance[0], batch.radiance[i], atol=1e-12)


# --- ground truth -----------------------------------------------------------------------------


def test_rendering_carries_the_ground_truth() -> None:
    poses = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, math.pi / 2]])
    balls = np.array([[0.3, 0.05], [0.0, 0.1], [np.nan, np.nan]])
    out = render(poses, balls, turn_rate=[0.0, 1.0, 0.0], rng=9)
    assert isinstance(out, Rendering) and len(out) == 3
    assert out.scanlines.dtype == np.uint8 and out.scanlines.shape == (3, 64)
    assert out.labels.dtype == np.int8 and out.distance.shape == out.radiance.shape == (3, 64)
    assert out.gain.shape == out.ball_distance.shape == out.turn_rate.shape == (3,)
    # Frame 0: ball seen, its distance from the camera; frame 1: ball beside; frame 2: none.
    np.testing.assert_allclose(out.ball_distance[0], math.hypot(0.3 - OFFSET, 0.05))
    assert np.isnan(out.ball_distance[1]) and np.isnan(out.ball_distance[2])
    ball_px = np.flatnonzero(out.labels[0] == Label.BALL)
    np.testing.assert_array_equal(out.ball_extent[0], [ball_px.min(), ball_px.max()])
    np.testing.assert_array_equal(out.ball_extent[1:], [[-1, -1], [-1, -1]])
    goal_px = np.flatnonzero(out.labels[1] == Label.GOAL)
    np.testing.assert_array_equal(out.goal_extent[1], [goal_px.min(), goal_px.max()])
    np.testing.assert_array_equal(out.goal_extent[2], [-1, -1])
    np.testing.assert_array_equal(out.robot_pose, poses)
    assert np.all(np.isnan(out.ball_xy[2])) and np.all(np.isnan(out.opponent_pose))
    np.testing.assert_array_equal(out.turn_rate, [0.0, 1.0, 0.0])
    assert out.seed == 9 and out.camera_seed == 0


def test_opponent_is_rendered_dark() -> None:
    out = render([0.0, 0.0, math.pi / 2], opponent_pose=[0.0, 0.15, 0.0], noiseless=True)
    robot = out.labels[0] == Label.ROBOT
    assert robot.any()
    assert out.radiance[0][robot].max() < out.radiance[0][~robot].min()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**20), n=st.integers(1, 30))
def test_random_batches_are_well_formed(seed: int, n: int) -> None:
    poses, balls, omega = _mixed_batch(n, seed)
    out = render(poses, balls, turn_rate=omega, rng=seed)
    assert np.all((out.labels >= 0) & (out.labels <= 3))
    assert np.all(np.isfinite(out.radiance)) and np.all(out.radiance > 0)
    assert np.all((out.gain >= 0.8) & (out.gain <= 1.25))
    seen = out.ball_extent[:, 0] >= 0
    np.testing.assert_array_equal(seen, np.isfinite(out.ball_distance))
    np.testing.assert_array_equal(seen, np.any(out.labels == Label.BALL, axis=1))


# --- bad input --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"robot_pose": np.zeros((2, 2))}, "robot_pose must have shape"),
        ({"robot_pose": [np.nan, 0.0, 0.0]}, "finite"),
        ({"robot_pose": [0.6, 0.0, 0.0]}, "outside the field"),
        ({"robot_pose": [0.5, 0.32, 0.0]}, "outside the field"),  # through a cut corner
        ({"robot_pose": "a,b,c"}, "numbers"),
        ({"robot_pose": np.zeros((0, 3))}, "no frames"),
        ({"ball_xy": [0.3]}, "ball_xy must have shape"),
        ({"ball_xy": [0.3, np.nan]}, "mixes"),
        ({"ball_xy": [0.02, 0.0]}, "overlaps the robot"),
        ({"ball_xy": [0.9, 0.0]}, "off the field"),
        ({"ball_xy": [0.0, 0.34]}, "crosses a wall"),  # centre on the side wall
        ({"ball_xy": [0.0, 0.34 - 0.032]}, "crosses a wall"),  # 1 mm into it
        ({"ball_xy": [0.5, 0.315]}, "crosses a wall"),  # through a cut corner
        ({"ball_xy": [0.595, 0.15]}, "crosses a wall"),  # in a goal box's corner
        ({"ball_xy": [0.55, 0.14]}, "crosses a wall"),  # through a box's side wall
        ({"ball_xy": [0.525, 0.16]}, "crosses a wall"),  # on a post
        ({"ball_xy": [math.inf, math.inf]}, "infinity"),
        ({"ball_xy": [0.3, -math.inf]}, "infinity"),
        ({"opponent_pose": [math.inf, math.inf, math.inf]}, "infinity"),
        ({"opponent_pose": [0.3, 0.0, math.nan]}, "mixes"),
        ({"turn_rate": 50.0}, "max_blur_turn_rate"),
        ({"ball_xy": np.zeros((3, 2)) + 0.2}, "rows"),
        ({"opponent_pose": [0.04, 0.0, 0.0]}, "overlaps the robot"),
        ({"opponent_pose": [0.3, 0.05, 0.0], "ball_xy": [0.3, 0.0]}, "overlaps the ball"),
        ({"turn_rate": [1.0, 2.0]}, "turn_rate"),
        ({"turn_rate": math.inf}, "finite"),
        ({"rng": -1}, "rng"),
        ({"rng": 1.5}, "rng"),
    ],
)
def test_bad_inputs_raise_input_error(kwargs: dict, message: str) -> None:
    args = {"robot_pose": [0.0, 0.0, 0.0]} | kwargs
    pose = args.pop("robot_pose")
    with pytest.raises(InputError, match=message):
        render(pose, **args)
    with pytest.raises(ValueError):
        render(pose, **args)


def test_errors_name_the_frame() -> None:
    poses = np.zeros((3, 3))
    with pytest.raises(InputError, match="frame 2"):
        render(np.r_[poses[:2], [[0.0, 0.0, np.nan]]])
    with pytest.raises(InputError, match="frame 1"):
        render(poses, [[0.3, 0.0], [math.inf, math.inf], [0.3, 0.0]])
    with pytest.raises(InputError, match="frame 2"):
        render(poses, [[0.3, 0.0], [0.3, 0.0], [0.5, 0.315]])


def test_a_turning_frame_alone_renders_as_in_a_mixed_batch() -> None:
    # Alone, a turning frame casts its guard rays with its pixels; in a batch with a still frame
    # they are cast apart (and the batch's widest smear sets how many): the same frame, up to the
    # last bits of the blur's running sums.
    rng = np.random.default_rng(4)
    pose = sample_robot_poses(40, rng)
    ball = sample_ball_positions(40, rng, avoid=pose)
    omega = rng.uniform(-11, 11, 40)
    still = np.array([[0.0, 0.0, 0.0]])
    batch = render(
        np.vstack([still, pose]),
        np.vstack([[np.nan, np.nan], ball]),
        turn_rate=np.r_[0.0, omega],
        noiseless=True,
    )
    for i in range(40):
        alone = render(pose[i], ball[i], turn_rate=omega[i], noiseless=True)
        np.testing.assert_array_equal(alone.scanlines[0], batch.scanlines[i + 1])
        np.testing.assert_allclose(alone.radiance[0], batch.radiance[i + 1], rtol=1e-12)
        np.testing.assert_array_equal(alone.labels[0], batch.labels[i + 1])
