"""The camera's image chain: geometry → shading → ball texture → motion blur → gain → noise → uint8.

Everything is vectorised over frames; frames are processed in blocks of
:data:`~linescan.world.rays.CHUNK_FRAMES` so that the (frames, pixels) temporaries stay in
cache. The model and its numbers are those of ``docs/world.md``, which also states each choice
they leave open (the blur is an exact box filter in angle over the piecewise-constant centre-ray
radiance, with guard rays beyond the image borders for what the turn sweeps into view).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from linescan.errors import InputError
from linescan.labels import Label, label_runs_extent
from linescan.optics import angle_to_pixel, pixel_angles, pixel_edges
from linescan.validation import as_count, as_generator, as_seed
from linescan.world.camera import camera_position
from linescan.world.config import DEFAULT_WORLD, CameraSpec, WorldSpec
from linescan.world.rays import CHUNK_FRAMES, cast_rays
from linescan.world.scene import check_frames

__all__ = [
    "CAMERA_STREAM",
    "MAX_BLUR_GUARD_WIDTHS",
    "Rendering",
    "fixed_pattern",
    "illumination",
    "render",
    "surface_term",
]

#: Most guard rays cast beyond each image border for the blur, in image widths (the camera's
#: ``n_pixels`` each): enough for the fastest turn (``CameraSpec.max_blur_turn_rate``, 45 rad/s)
#: of the K213 (which needs a whole width) and of the other presets; a camera whose bound needs
#: more repeats the outermost guard ray's radiance beyond them.
MAX_BLUR_GUARD_WIDTHS = 1

#: Spawn key that sets the camera's fixed-pattern stream apart from every frame-noise stream:
#: the pattern of camera seed c is drawn from ``SeedSequence(c, spawn_key=(CAMERA_STREAM,))``,
#: never from ``default_rng(c)``, which a frame seed c would also give (ASCII "K213").
CAMERA_STREAM = 0x4B323133

# A blur narrower than this (radians) is no blur: skips a 0/0 for ω = 0 and denormal widths.
_MIN_BLUR = 1e-9

# Farthest angle from the heading (radians) that a blur window may reach: clear of tan's pole.
_MAX_REACH = 1.5


@dataclass(frozen=True, eq=False)
class Rendering:
    """A batch of N rendered frames and their ground truth (P: the camera's ``n_pixels``).

    Attributes
    ----------
    scanlines : numpy.ndarray of uint8, shape (N, P)
        Grey levels as the camera reports them.
    labels : numpy.ndarray of int8, shape (N, P)
        Class of the surface each pixel's centre ray hits at mid-exposure.
    distance : numpy.ndarray of float, shape (N, P)
        Camera-to-hit distance of each centre ray at mid-exposure, metres.
    radiance : numpy.ndarray of float, shape (N, P)
        Noiseless radiance ``ρ·S·E`` after motion blur, before the sensor (no texture, no gain).
    gain : numpy.ndarray of float, shape (N,)
        Exposure gain of each frame.
    ball_distance : numpy.ndarray of float, shape (N,)
        Camera to ball centre, metres; NaN when no pixel is labelled BALL.
    ball_extent, goal_extent : numpy.ndarray of int64, shape (N, 2)
        First and last pixel labelled BALL (GOAL); ``(-1, -1)`` when there is none.
    robot_pose : numpy.ndarray of float, shape (N, 3)
    ball_xy : numpy.ndarray of float, shape (N, 2)
        NaN rows where there is no ball on the field.
    opponent_pose : numpy.ndarray of float, shape (N, 3)
        NaN rows where there is no opponent.
    turn_rate : numpy.ndarray of float, shape (N,)
        ω in rad/s during the exposure.
    seed : int or None
        The seed of the per-frame noise (ball texture, read noise); None when a Generator was
        passed.
    camera_seed : int
        The seed of the camera's fixed-pattern noise.
    noiseless : bool
        Whether texture, fixed-pattern and read noise were left out.
    """

    scanlines: np.ndarray
    labels: np.ndarray
    distance: np.ndarray
    radiance: np.ndarray
    gain: np.ndarray
    ball_distance: np.ndarray
    ball_extent: np.ndarray
    goal_extent: np.ndarray
    robot_pose: np.ndarray
    ball_xy: np.ndarray
    opponent_pose: np.ndarray
    turn_rate: np.ndarray
    seed: int | None
    camera_seed: int
    noiseless: bool

    def __len__(self) -> int:
        return int(self.scanlines.shape[0])


def illumination(distance: np.ndarray | float, world: WorldSpec = DEFAULT_WORLD) -> np.ndarray:
    """Illumination by distance, ``E(d) = 0.45 + 0.55·exp(-d / 0.35)``.

    Parameters
    ----------
    distance : array_like of float, any shape
        Metres from the camera.
    world : WorldSpec

    Returns
    -------
    numpy.ndarray of float, same shape
    """
    sh = world.shading
    d = np.asarray(distance, dtype=float)
    return sh.illumination_floor + sh.illumination_amplitude * np.exp(-d / sh.illumination_decay)


@lru_cache(maxsize=16)
def _surface_tables(world: WorldSpec) -> tuple[np.ndarray, np.ndarray]:
    """ρ·base and ρ·slope of ``S = base + slope·cos α``, indexed by label code."""
    sh = world.shading
    base = np.full(len(Label), sh.matte_base)
    slope = np.full(len(Label), sh.matte_slope)
    base[Label.BALL] = sh.ball_base
    slope[Label.BALL] = sh.ball_slope
    rho = world.reflectance
    return rho * base, rho * slope


def surface_term(
    labels: np.ndarray, cos_incidence: np.ndarray, world: WorldSpec = DEFAULT_WORLD
) -> np.ndarray:
    """Surface term: ``S = 0.85 + 0.15·cos α`` (walls, goal, robots), ``0.55 + 0.45·cos α`` (ball).

    Parameters
    ----------
    labels : array_like of int, any shape
        Label codes of the surfaces.
    cos_incidence : array_like of float, same shape
        Cosine of the incidence angle.
    world : WorldSpec

    Returns
    -------
    numpy.ndarray of float, same shape
    """
    sh = world.shading
    lab = np.asarray(labels)
    cos_a = np.asarray(cos_incidence, dtype=float)
    ball = lab == Label.BALL
    return (
        np.where(ball, sh.ball_base, sh.matte_base)
        + np.where(ball, sh.ball_slope, sh.matte_slope) * cos_a
    )


def fixed_pattern(camera_seed: int = 0, world: WorldSpec = DEFAULT_WORLD) -> np.ndarray:
    """The per-pixel gain ``1 + 0.02·m_i`` of the camera with this seed.

    ``m_i`` are drawn from a stream of their own, ``SeedSequence(camera_seed,
    spawn_key=(CAMERA_STREAM,))``, so that they never repeat the draws of a frame seed equal to
    the camera seed (the read noise of ``render(..., rng=0, camera_seed=0)`` would otherwise be
    the pattern itself wherever no ball is seen).

    Parameters
    ----------
    camera_seed : int
        Identifies the camera (an int ≥ 0); its pattern never changes.
    world : WorldSpec

    Returns
    -------
    numpy.ndarray of float, shape (P,)
        P = ``world.camera.n_pixels``.

    Raises
    ------
    InputError
        On a seed that is not an int ≥ 0.
    """
    seed = as_seed(camera_seed, "camera_seed")
    return _fixed_pattern(seed, world.camera.n_pixels, world.sensor.fixed_pattern_std)


@lru_cache(maxsize=64)
def _fixed_pattern(camera_seed: int, n_pixels: int, std: float) -> np.ndarray:
    stream = np.random.SeedSequence(camera_seed, spawn_key=(CAMERA_STREAM,))
    pattern = 1.0 + std * np.random.default_rng(stream).standard_normal(n_pixels)
    pattern.flags.writeable = False
    return pattern


def _radiance(
    distance: np.ndarray, labels: np.ndarray, cos_inc: np.ndarray, world: WorldSpec
) -> np.ndarray:
    """Noiseless radiance ``ρ·S·E(d)`` of each ray."""
    rho_base, rho_slope = _surface_tables(world)
    return (rho_base[labels] + rho_slope[labels] * cos_inc) * illumination(distance, world)


def _blur_guard(width: float, camera: CameraSpec) -> int:
    """Guard rays needed on each side for a smear of ``width`` radians."""
    reach = min(camera.fov / 2.0 + width / 2.0, _MAX_REACH)  # stay clear of tan's pole
    most = MAX_BLUR_GUARD_WIDTHS * camera.n_pixels
    return int(min(math.ceil(-angle_to_pixel(reach, camera)) + 1, most))


@lru_cache(maxsize=256)
def _blur_grid(camera: CameraSpec, guard: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Left edges and widths (in s = -angle, ascending) of the extended cells, and image centres."""
    s_edges = -pixel_edges(camera, guard)
    return s_edges[:-1], np.diff(s_edges), -pixel_angles(camera)


def _box_blur(
    radiance: np.ndarray, width: np.ndarray, guard: int, camera: CameraSpec
) -> np.ndarray:
    """Average each row over ``width`` radians of viewing angle around each image pixel.

    ``radiance`` is (m, S, P + 2·guard): S sources per frame over the extended pixels (cells
    of the pinhole grid, radiance constant over a cell); ``width`` is (m,). The average of a
    piecewise-constant function is a difference of its running integral F, which is linear
    inside a cell: F(q) = C[k] + (q - s_k)·L[k] for q in cell k. Queries beyond the guard rays
    extend the outermost cell. Returns (m, S, P), P the camera's pixels.
    """
    s_left, s_width, s_centre = _blur_grid(camera, guard)
    n_frames, n_sources, n_cells = radiance.shape
    # Running integral minus its linear part, so that F(q) = offset[k] + q·L[k].
    running = np.cumsum(radiance * s_width, axis=2)
    offset = running - radiance * (s_left + s_width)
    flat_offset = offset.reshape(-1)
    flat_rad = radiance.reshape(-1)
    # First flat index of each (frame, source) row.
    row_start = (np.arange(n_frames * n_sources) * n_cells).reshape(n_frames, n_sources, 1)
    half = width[:, np.newaxis] / 2.0
    integral = []
    for q in (s_centre - half, s_centre + half):  # (m, P)
        k = np.floor(angle_to_pixel(-q, camera)).astype(np.intp)
        k += guard
        np.clip(k, 0, n_cells - 1, out=k)
        index = row_start + k[:, np.newaxis, :]
        integral.append(flat_offset.take(index) + q[:, np.newaxis, :] * flat_rad.take(index))
    return (integral[1] - integral[0]) / width[:, np.newaxis, np.newaxis]


def _check_turn_bound(camera: CameraSpec) -> None:
    """The widest smear must keep every window's ends clear of tan's pole (the pinhole map)."""
    reach = camera.fov / 2.0 + camera.max_blur_turn_rate * camera.exposure_time / 2.0
    if not reach < _MAX_REACH:
        raise InputError(
            f"camera.max_blur_turn_rate {camera.max_blur_turn_rate:g} rad/s smears the image out"
            f" to {reach:.3g} rad from the heading; the blur needs < {_MAX_REACH} rad"
        )


def _scene_radiance(
    cam_xy: np.ndarray,
    heading: np.ndarray,
    angles: np.ndarray,
    ball: np.ndarray | None,
    opponent: np.ndarray | None,
    blur_width: np.ndarray,
    gen: np.random.Generator,
    noiseless: bool,
    world: WorldSpec,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What reaches the pixels of m frames: rays cast, shaded, textured, blurred while turning.

    Returns the distance and label of each pixel's ray, the clean radiance (no texture) and the
    radiance seen (with the ball's texture unless ``noiseless``), each (m, P).
    """
    camera = world.camera
    turning = np.flatnonzero(blur_width > _MIN_BLUR)
    guard_rays = None
    if turning.size == blur_width.size:
        # Every frame turns (a turning robot's one frame): cast its guard rays with its pixels,
        # the same rays in one call instead of two.
        guard = _blur_guard(float(blur_width.max()), camera)
        n_pix = camera.n_pixels
        ext_dist, ext_lab, ext_cos = cast_rays(
            cam_xy, heading, pixel_angles(camera, guard), ball, opponent, world
        )
        inner = slice(guard, guard + n_pix)
        outer = np.r_[0:guard, guard + n_pix : n_pix + 2 * guard]
        dist, lab, cos_inc = ext_dist[:, inner], ext_lab[:, inner], ext_cos[:, inner]
        guard_rays = (ext_dist[:, outer], ext_lab[:, outer], ext_cos[:, outer])
    else:
        dist, lab, cos_inc = cast_rays(cam_xy, heading, angles, ball, opponent, world)
    clean = _radiance(dist, lab, cos_inc, world)
    seen = clean if noiseless else _textured(clean, lab, gen, world)
    if turning.size:
        clean, seen = _blur_turning(
            clean,
            seen,
            turning,
            blur_width[turning],
            cam_xy[turning],
            heading[turning],
            None if ball is None else ball[turning],
            None if opponent is None else opponent[turning],
            gen,
            noiseless,
            world,
            guard_rays,
        )
    return dist, lab, clean, seen


def _sensor_levels(
    seen: np.ndarray,
    pattern: np.ndarray | None,
    gen: np.random.Generator,
    noiseless: bool,
    world: WorldSpec,
) -> tuple[np.ndarray, np.ndarray]:
    """The sensor: automatic gain, fixed pattern, read noise, quantisation to 0..max_level.

    Returns the grey levels (m, P) as floats holding integers, and each frame's gain (m,).
    """
    sensor, camera = world.sensor, world.camera
    frame_gain = np.clip(
        (sensor.target_mean / seen.mean(axis=1)) ** sensor.gain_exponent,
        sensor.gain_min,
        sensor.gain_max,
    )
    signal = frame_gain[:, np.newaxis] * seen
    if not noiseless:
        signal *= pattern
        signal += sensor.read_noise_std * gen.standard_normal(signal.shape)
    signal *= camera.max_level
    np.rint(signal, out=signal)
    np.clip(signal, 0, camera.max_level, out=signal)
    return signal, frame_gain


def render(
    robot_pose: np.ndarray,
    ball_xy: np.ndarray | None = None,
    *,
    opponent_pose: np.ndarray | None = None,
    turn_rate: np.ndarray | float | None = None,
    rng: np.random.Generator | int | None = None,
    camera_seed: int = 0,
    noiseless: bool = False,
    clamp: bool = False,
    world: WorldSpec = DEFAULT_WORLD,
) -> Rendering:
    """Render the scanlines of the world's camera (by default the K213) for a batch of scenes.

    Parameters
    ----------
    robot_pose : array_like of float, shape (N, 3) or (3,)
        ``(x, y, θ)`` of the robot carrying the camera; its body clear of every wall by its
        radius, on the playing area, in a goal box or across a goal mouth (as a robot drives).
        One frame is a batch of one.
    ball_xy : array_like of float, shape (N, 2) or (2,), optional
        Ball centre per frame: clear of every wall by the ball's radius (on the playing area, in
        a goal box or across a goal mouth; see :func:`~linescan.world.geometry.disc_fits`) and
        not overlapping a robot. A row of NaN, or None for every frame, means no ball.
    opponent_pose : array_like of float, shape (N, 3) or (3,), optional
        An opponent robot per frame, its body placed as the robot's; NaN rows (or None) mean none.
    turn_rate : float or array_like of float, shape (N,), optional
        ω in rad/s during the exposure (default 0: no motion blur); |ω| at most
        ``world.camera.max_blur_turn_rate`` (45 rad/s; a Khepera turns at most ~11.5).
    rng : numpy.random.Generator or int or None
        Source of the per-frame noise (ball texture, read noise); an int is a seed, None is
        seed 0, so that a bare call is reproducible. Same seed and inputs give the same bytes.
    camera_seed : int
        Seed (int ≥ 0) of the camera's fixed-pattern noise (fixed for a camera, not redrawn per
        frame), drawn from a stream of its own (see :func:`fixed_pattern`).
    noiseless : bool
        Leave out the ball texture, fixed-pattern and read noise (geometry, shading, blur and
        gain are kept); consumes no random numbers.
    clamp : bool
        Render states a physics solver produces instead of refusing them: bodies a hair inside a
        wall or one another are first moved to contact
        (:func:`~linescan.world.scene.clamp_to_contact`); the returned poses are the clamped
        ones. Only shapes, NaN and the turn rate are still checked.
    world : WorldSpec
        The scene's numbers.

    Returns
    -------
    Rendering
        Scanlines, ground truth and the inputs, batched over N.

    Raises
    ------
    InputError
        On malformed arrays, frame counts that disagree, infinite values or non-finite poses and
        turn rates, objects off the field, crossing a wall or overlapping, a turn faster than
        the blur's bound, or a bad seed.
    """
    pose, ball, opponent, omega = check_frames(
        robot_pose, ball_xy, opponent_pose, turn_rate, world, clamp
    )
    # The batch's outputs are allocated below; a bound on the frames keeps them in memory.
    as_count(pose.shape[0], "the frames of robot_pose")
    gen, seed = as_generator(rng)
    camera_seed = as_seed(camera_seed, "camera_seed")
    _check_turn_bound(world.camera)
    camera = world.camera
    n = pose.shape[0]
    n_pix = camera.n_pixels
    pattern = None if noiseless else fixed_pattern(camera_seed, world)
    angles = pixel_angles(camera)
    cam_xy = camera_position(pose, world)
    blur_width = np.abs(omega) * camera.exposure_time

    scanlines = np.empty((n, n_pix), dtype=np.uint8)
    labels = np.empty((n, n_pix), dtype=np.int8)
    distance = np.empty((n, n_pix))
    radiance = np.empty((n, n_pix))
    gain = np.empty(n)
    for start in range(0, n, CHUNK_FRAMES):
        part = slice(start, min(start + CHUNK_FRAMES, n))
        dist, lab, clean, seen = _scene_radiance(
            cam_xy[part],
            pose[part, 2:3],
            angles,
            ball[part],
            opponent[part, :2],
            blur_width[part],
            gen,
            noiseless,
            world,
        )
        scanlines[part], gain[part] = _sensor_levels(seen, pattern, gen, noiseless, world)
        labels[part] = lab
        distance[part] = dist
        radiance[part] = clean

    ball_extent = label_runs_extent(labels, Label.BALL, mode="span")
    ball_seen = ball_extent[:, 0] >= 0
    ball_distance = np.where(ball_seen, np.hypot(*(ball - cam_xy).T), np.nan)
    return Rendering(
        scanlines=scanlines,
        labels=labels,
        distance=distance,
        radiance=radiance,
        gain=gain,
        ball_distance=ball_distance,
        ball_extent=ball_extent,
        goal_extent=label_runs_extent(labels, Label.GOAL, mode="span"),
        robot_pose=pose,
        ball_xy=ball,
        opponent_pose=opponent,
        turn_rate=omega,
        seed=seed,
        camera_seed=camera_seed,
        noiseless=bool(noiseless),
    )


def _textured(
    radiance: np.ndarray, labels: np.ndarray, gen: np.random.Generator, world: WorldSpec
) -> np.ndarray:
    """Radiance with the ball's per-pixel texture ``1 + 0.10·n`` (a copy; draws one n per pixel)."""
    ball = labels == Label.BALL
    out = radiance.copy()
    n_ball = int(np.count_nonzero(ball))
    if n_ball:
        out[ball] *= 1.0 + world.ball.texture_std * gen.standard_normal(n_ball)
    return out


def _blur_turning(
    clean: np.ndarray,
    seen: np.ndarray,
    turning: np.ndarray,
    width: np.ndarray,
    cam_xy: np.ndarray,
    heading: np.ndarray,
    ball_xy: np.ndarray | None,
    opponent_xy: np.ndarray | None,
    gen: np.random.Generator | None,
    noiseless: bool,
    world: WorldSpec,
    guard_rays: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Motion-blur the rows ``turning`` of ``clean`` and ``seen``, in place; returns them.

    Guard rays beyond the image borders are cast for these frames so that the smear brings in
    what the turn sweeps into view (or taken from ``guard_rays``: distance, label and cos of
    incidence, (m, 2·guard), when the caller cast them already).
    """
    camera = world.camera
    guard = _blur_guard(float(width.max()), camera)
    if guard_rays is None:
        ext_angles = pixel_angles(camera, guard)
        outside = np.r_[ext_angles[:guard], ext_angles[guard + camera.n_pixels :]]
        guard_rays = cast_rays(cam_xy, heading, outside, ball_xy, opponent_xy, world)
    g_dist, g_lab, g_cos = guard_rays
    g_clean = _radiance(g_dist, g_lab, g_cos, world)
    g_seen = g_clean if noiseless else _textured(g_clean, g_lab, gen, world)

    sources = [clean[turning]] if noiseless else [clean[turning], seen[turning]]
    guards = [g_clean] if noiseless else [g_clean, g_seen]
    ext = np.stack(
        [
            np.concatenate([g[:, :guard], src, g[:, guard:]], axis=1)
            for src, g in zip(sources, guards, strict=True)
        ],
        axis=1,
    )  # (m, sources, P + 2·guard)
    blurred = _box_blur(ext, width, guard, camera)
    clean[turning] = blurred[:, 0]
    if noiseless:
        return clean, clean
    seen[turning] = blurred[:, 1]
    return clean, seen
