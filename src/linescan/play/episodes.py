"""Sequences of frames from the simulator in motion: the ``episodes`` protocol.

An episode is one robot's camera frames at the control rate (20 Hz) while it plays in the
simulated world (:class:`~linescan.platform.simulated.SimulatedPlatform`): its frames follow
one another in time, and each carries the odometry as the robot reads it (the wheel encoders'
counters, with the wheels' slip in them) beside the truth of every other set. Four kinds of
episode are mixed:

* **behaviour** — the robot plays (search, approach, dribble, avoid: :mod:`linescan.behaviour`)
  on perfect perception (the frame's true labels), so that it turns towards the ball, pushes it
  and loses it as a player does;
* **sweep** — scripted turns on the spot and curves, at rates drawn up to the robot's fastest
  turn, held for a random while, so that fast turns (strong motion blur, a ball crossing the view
  in a frame or two) are well represented;

each with and without an opponent (a second robot, playing), and with the ball at rest or
rolling from the start. A goal restarts play from a kick-off, which moves the robot: the frames
after it belong to a new episode.

:func:`sequence_starts` checks that a frame set is a valid sequence (time, episode ids and
odometry present; time strictly increasing at the control period within each episode; each
episode's frames contiguous) and names the frame where it is not.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from linescan.behaviour import DEFAULT_BEHAVIOUR, Player
from linescan.control.loop import ControlLoop, LoopHooks, LoopStep
from linescan.data.frames import SEQUENCE_ARRAYS, FrameSet
from linescan.errors import InputError
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.truth import truth_perceiver
from linescan.representations.robot import MotionRequest
from linescan.validation import (
    Count,
    Interval,
    Number,
    as_count,
    as_seed,
    check_fields,
    checked,
)
from linescan.world.config import DEFAULT_WORLD, WorldSpec

__all__ = ["EPISODE_BEHAVIOUR", "EPISODE_SPEC", "EpisodeSpec", "episodes", "sequence_starts"]

#: A share of episodes, of commands or of the top speed.
SHARE = Number(0.0, 1.0)


@dataclass(frozen=True)
class EpisodeSpec:
    """The make-up of the ``episodes`` protocol.

    Attributes
    ----------
    frames_per_episode : int
        Frames of an episode (100: 5 s at 20 Hz), unless a goal cuts it.
    sweep_share : float
        Share of episodes driven by scripted sweeps (the rest play).
    opponent_share : float
        Share of episodes with an opponent robot on the field.
    rolling_share : float
        Share of episodes whose ball starts rolling.
    ball_speed : tuple of float
        Range of the rolling ball's initial speed, m/s.
    sweep_turn_rate : tuple of float
        Range of a sweep's turn rate, rad/s (its sign is drawn too); the top is about the
        Khepera's fastest turn, ``2 · 0.30 / 0.052`` ≈ 11.5 rad/s.
    sweep_hold : tuple of float
        Range of the time a sweep keeps one command, seconds.
    sweep_drive_share : float
        Share of sweep commands that also drive forward (a curve rather than a turn on the spot).
    sweep_drive_speed : float
        Forward speed of such a curve, as a share of the fastest wheel speed.
    """

    frames_per_episode: int = checked(100, Count(2))
    sweep_share: float = checked(0.5, SHARE)
    opponent_share: float = checked(0.5, SHARE)
    rolling_share: float = checked(0.5, SHARE)
    ball_speed: tuple[float, float] = checked((0.1, 0.5), Interval(0.0))
    sweep_turn_rate: tuple[float, float] = checked((0.5, 11.0), Interval(0.0))
    sweep_hold: tuple[float, float] = checked((0.2, 1.2), Interval(0.0))
    sweep_drive_share: float = checked(0.3, SHARE)
    sweep_drive_speed: float = checked(0.4, SHARE)

    def __post_init__(self) -> None:
        check_fields(self)
        if self.sweep_hold[1] == 0:
            raise InputError("EpisodeSpec.sweep_hold must allow a positive hold")


#: The protocol's default make-up.
EPISODE_SPEC = EpisodeSpec()

#: The behaviours the protocol's robots play with: as they were when the protocol was fixed
#: (each whole-goal sighting corrects 15 % of the heading error, odometry believes all the
#: encoders' travel; with ``Player(keep_on_pitch=False, flank_check=False)`` the believed pose
#: is not kept on the pitch and the flank sensors say nothing of a pushed ball), so that the
#: data sets drawn from it keep their frames byte for byte while the football player is
#: improved (``docs/data.md``).
EPISODE_BEHAVIOUR = replace(DEFAULT_BEHAVIOUR, heading_correction=0.15, slip_share=1.0)


def _split(total: int, share: float) -> tuple[int, int]:
    first = round(total * share)
    return first, total - first


class _Sweeps:
    """Scripted wheel commands for B robots: piecewise-constant turns and curves."""

    def __init__(self, n: int, spec: EpisodeSpec, max_speed: float, wheel_base: float, rng):
        self.spec, self.rng = spec, rng
        self.max_speed, self.wheel_base = max_speed, wheel_base
        self.speeds = np.zeros((n, 2))
        self.until = np.zeros(n)

    def command(self, time: float) -> np.ndarray:
        spec, rng = self.spec, self.rng
        due = np.flatnonzero(self.until <= time)
        if due.size:
            k = due.size
            rate = rng.uniform(*spec.sweep_turn_rate, size=k) * rng.choice([-1.0, 1.0], size=k)
            drive = rng.random(k) < spec.sweep_drive_share
            forward = np.where(drive, spec.sweep_drive_speed * self.max_speed, 0.0)
            half_diff = 0.5 * rate * self.wheel_base
            speeds = np.column_stack([forward - half_diff, forward + half_diff])
            # Keep the turn rate when a wheel would exceed its limit: scale the forward part down.
            excess = np.max(np.abs(speeds), axis=1) - self.max_speed
            speeds -= np.where(excess > 0, np.sign(forward) * excess, 0.0)[:, np.newaxis]
            self.speeds[due] = np.clip(speeds, -self.max_speed, self.max_speed)
            self.until[due] = time + rng.uniform(*spec.sweep_hold, size=k)
        return self.speeds


def _run_group(
    n_matches: int,
    opponent: bool,
    sweep: bool,
    n_steps: int,
    seed: np.random.SeedSequence,
    spec: EpisodeSpec,
    camera_seed: int,
    world: WorldSpec,
) -> dict[str, np.ndarray]:
    """Play one kind of episode in ``n_matches`` matches; robot 0's frames, step-major."""
    platform_seed, ball_seed, sweep_seed = seed.spawn(3)
    k = 2 if opponent else 1
    platform = SimulatedPlatform(
        n_matches,
        k,
        seed=int(platform_seed.generate_state(1)[0]),
        kickoff="random",
        camera_seed=camera_seed,
        world=world,
    )
    ball_rng = np.random.default_rng(ball_seed)
    rolling = np.flatnonzero(ball_rng.random(n_matches) < spec.rolling_share)
    observation = platform.observe()
    if rolling.size:
        truth = platform.truth
        speed = ball_rng.uniform(*spec.ball_speed, size=rolling.size)
        heading = ball_rng.uniform(-np.pi, np.pi, size=rolling.size)
        observation = platform.place(
            truth.robot_pose.reshape(n_matches, k, 3)[rolling],
            truth.ball_xy[rolling],
            matches=rolling,
            ball_velocity=speed[:, np.newaxis]
            * np.column_stack([np.cos(heading), np.sin(heading)]),
        )
    description = platform.description
    player = Player(
        description, platform.pitch, EPISODE_BEHAVIOUR, keep_on_pitch=False, flank_check=False
    )
    sweeps = _Sweeps(
        n_matches,
        spec,
        description.max_wheel_speed,
        description.wheel_base,
        np.random.default_rng(sweep_seed),
    )
    own = np.arange(n_matches) * k
    records: dict[str, list[np.ndarray]] = {name: [] for name in _RECORDED}

    def before(loop: ControlLoop) -> bool:
        # Every step's frame is recorded, the last one too; the robots act on all but the last.
        _record(records, loop.observation, platform.truth, own)
        return loop.steps == n_steps - 1

    def command(loop: ControlLoop, now: LoopStep) -> MotionRequest:
        speeds = now.request.wheel_speeds
        if sweep:
            speeds = np.array(speeds, dtype=float)
            speeds[own] = sweeps.command(now.observation.time)
        return MotionRequest(speeds)

    hooks = LoopHooks(before=before, command=command)
    ControlLoop(platform, player, truth_perceiver(platform), hooks, observation).run()
    return {name: np.stack(parts) for name, parts in records.items()}


_RECORDED = (
    "scanlines",
    "labels",
    "ball_distance",
    "ball_extent",
    "goal_extent",
    "robot_pose",
    "ball_xy",
    "turn_rate",
    "opponent_pose",
    "time",
    "encoders",
    "placed",
)


def _record(records, observation, truth, own: np.ndarray) -> None:
    shot = truth.rendering
    records["scanlines"].append(observation.scanline[own])
    for name in ("labels", "ball_distance", "ball_extent", "goal_extent", "robot_pose"):
        records[name].append(np.asarray(getattr(shot, name))[own])
    records["ball_xy"].append(np.asarray(shot.ball_xy)[own])
    records["turn_rate"].append(np.asarray(shot.turn_rate)[own])
    records["opponent_pose"].append(np.asarray(shot.opponent_pose)[own])
    records["time"].append(np.full(own.size, observation.time))
    records["encoders"].append(observation.encoders[own])
    records["placed"].append(np.all(np.isfinite(observation.placement[own]), axis=1))


def episodes(
    seed: int = 0,
    *,
    n: int = 2000,
    camera_seed: int = 0,
    spec: EpisodeSpec = EPISODE_SPEC,
    world: WorldSpec = DEFAULT_WORLD,
) -> FrameSet:
    """Consecutive frames of robots playing and sweeping in the simulator.

    Parameters
    ----------
    seed : int
        Seeds every draw; the same seed gives the same bytes.
    n : int
        Number of frames (≥ ``spec.frames_per_episode``); the last episode is cut to fit.
    camera_seed : int
        The cameras' fixed-pattern noise.
    spec : EpisodeSpec
        The make-up of the set.
    world : WorldSpec
        Every number of the world.

    Returns
    -------
    FrameSet
        Frames episode after episode, in time order within each; with ``time``, ``episode``,
        ``encoders`` and the usual truth (``robot_pose`` is the true pose). ``meta`` holds the
        control period and, per episode, its kind (``behaviour`` or ``sweep``), whether it has an
        opponent and whether its ball started rolling is not kept (the truth shows it).

    Raises
    ------
    InputError
        On a bad seed, count or spec.
    """
    seed = as_seed(seed, "seed")
    camera_seed = as_seed(camera_seed, "camera_seed")
    if not isinstance(spec, EpisodeSpec):
        raise InputError(f"spec must be an EpisodeSpec; got {type(spec).__name__}")
    per = spec.frames_per_episode
    n = as_count(n, "n", minimum=per)
    n_episodes = math.ceil(n / per)
    n_sweep, n_play = _split(n_episodes, spec.sweep_share)
    groups = []
    for sweep, count in ((True, n_sweep), (False, n_play)):
        with_opponent, alone = _split(count, spec.opponent_share)
        groups += [(sweep, True, with_opponent), (sweep, False, alone)]
    seeds = np.random.SeedSequence(seed).spawn(len(groups))
    parts: list[dict[str, np.ndarray]] = []
    kinds: list[str] = []
    opponents: list[bool] = []
    for (sweep, opponent, count), group_seed in zip(groups, seeds, strict=True):
        if count == 0:
            continue
        run = _run_group(count, opponent, sweep, per, group_seed, spec, camera_seed, world)
        # Step-major (steps, matches, ...) to episode-major (matches · steps, ...).
        parts.append({k: np.swapaxes(v, 0, 1).reshape(-1, *v.shape[2:]) for k, v in run.items()})
        kinds += ["sweep" if sweep else "behaviour"] * count
        opponents += [opponent] * count
    joined = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    # An episode is one match's run; a kick-off after a goal (a placement) starts a new one.
    match = np.repeat(np.arange(len(kinds)), per)
    placed = joined.pop("placed")
    starts = np.r_[True, match[1:] != match[:-1]] | placed
    episode = np.cumsum(starts) - 1
    keep = slice(0, n)
    arrays = {k: v[keep] for k, v in joined.items()}
    episode = episode[keep]
    match = match[keep]
    first_of = np.flatnonzero(np.r_[True, episode[1:] != episode[:-1]])
    meta = {
        "generator": "episodes",
        "seed": seed,
        "camera_seed": camera_seed,
        "control_period": world.control.period,
        "spec": {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(spec).items()},
        "episode_kind": [kinds[m] for m in match[first_of]],
        "episode_opponent": [opponents[m] for m in match[first_of]],
    }
    return FrameSet(**arrays, episode=episode, meta=meta, camera=world.camera.line)


def sequence_starts(frames: FrameSet, period: float | None = None) -> np.ndarray:
    """Check that frames form sequences; which frames start an episode.

    Parameters
    ----------
    frames : FrameSet
        Frames with ``time``, ``episode`` and ``encoders``.
    period : float, optional
        The control period; default ``meta["control_period"]``, else the median step.

    Returns
    -------
    numpy.ndarray of bool, shape (N,)
        True at the first frame of each episode.

    Raises
    ------
    InputError
        Naming the missing array, or the frame where time runs backwards or stands still, jumps
        by more than 1.5 periods (a gap: frames are missing), or an episode id comes back after
        another episode.
    """
    missing = [name for name in SEQUENCE_ARRAYS if getattr(frames, name) is None]
    if missing:
        what = {"time": "the time", "episode": "episode ids", "encoders": "the odometry"}
        raise InputError(
            "not a sequence: it has no "
            + " and no ".join(f"'{m}' column ({what[m]})" for m in missing)
        )
    time, episode = frames.time, frames.episode
    starts = np.r_[True, episode[1:] != episode[:-1]]
    first = episode[starts]
    _, counts = np.unique(first, return_counts=True)
    if np.any(counts > 1):
        again = int(np.unique(first, return_counts=True)[0][counts > 1][0])
        rows = np.flatnonzero(starts & (episode == again))
        raise InputError(
            f"mixed episode ids: episode {again} comes back at frame {int(rows[1])} after other "
            "episodes (each episode's frames must be contiguous)"
        )
    step = np.diff(time)
    inside = ~starts[1:]
    if period is None:
        period = frames.meta.get("control_period") if isinstance(frames.meta, dict) else None
        if not isinstance(period, int | float) or not period > 0:
            period = float(np.median(step[inside])) if np.any(inside) else 1.0
    backwards = inside & (step <= 0)
    if backwards.any():
        row = int(np.argmax(backwards)) + 1
        raise InputError(
            f"time is not increasing at frame {row}: {time[row]:g} s after {time[row - 1]:g} s "
            f"in episode {int(episode[row])}"
        )
    gap = inside & (step > 1.5 * period)
    if gap.any():
        row = int(np.argmax(gap)) + 1
        raise InputError(
            f"gap in time at frame {row}: {step[row - 1]:g} s after the previous frame "
            f"(the control period is {period:g} s) in episode {int(episode[row])}"
        )
    return starts
