"""The robot interface: everything a controller may touch, and nothing more.

A controller reads an :class:`Observation` (the line camera's scanline, the eight infra-red
proximity readings and the wheel encoders' position counters) and answers a
:class:`MotionRequest` (two wheel speeds). :class:`Platform` is the contract that the simulated
robot and the real Khepera both implement, so that nothing above it (modeling, behaviour, the
Gymnasium environment) knows which one it drives. The nominal numbers a controller may use (wheel
base, encoder pulse, sensor mounting, the camera's :class:`~linescan.cameras.LineCameraSpec`) come
with the platform as a :class:`RobotDescription`; the real robot has no world model, so neither
has this module.

Everything is batched over robots: a platform drives ``n_robots`` bodies at once (the simulator
runs many matches side by side), and one real Khepera is a batch of one.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from linescan.cameras import LineCameraSpec
from linescan.errors import InputError

__all__ = ["MotionRequest", "Observation", "PitchDescription", "Platform", "RobotDescription"]


@dataclass(frozen=True)
class PitchDescription:
    """The pitch as the rules describe it: what a controller may know before it sees anything.

    Coordinates are each robot's own *attack frame*: origin on the centre spot, +x towards the goal
    the robot attacks, y to its left, headings counter-clockwise from +x. A platform that drives
    robots of both teams gives each its placement in its own attack frame.

    Attributes
    ----------
    length, width : float
        Playing area, metres; the goal the robot attacks has its mouth on ``x = length / 2``.
    goal_width : float
        Width of each goal mouth, centred on ``y = 0``.
    corner_cut : float
        Legs of the triangle each 45° corner wall cuts off.
    goal_depth : float
        Depth of each goal box behind its mouth (FIRA KheperaSot Law 1(c): 70 mm): a robot may
        drive into it.
    """

    length: float
    width: float
    goal_width: float
    corner_cut: float
    goal_depth: float = 0.07


@dataclass(frozen=True)
class RobotDescription:
    """What a controller knows of its robot: nominal numbers, not the simulator's truth.

    Attributes
    ----------
    body_radius : float
        Radius of the round body, metres.
    wheel_base : float
        Distance between the two wheels' contact points, metres.
    max_wheel_speed : float
        Fastest wheel speed a :class:`MotionRequest` may ask for, m/s (larger requests are
        clipped by the platform).
    pulse_length : float
        Wheel travel of one encoder pulse, metres (1/12 mm on a Khepera I).
    control_period : float
        Seconds between two control steps of :meth:`Platform.step` (0.05 s: 20 Hz). On a real
        robot it is the period the platform aims at; :attr:`Observation.time` says what it got.
    proximity_angles : tuple of float
        Direction of each infra-red sensor from the heading, radians, counter-clockwise positive
        (eight on a Khepera: s0 +85° … s5 −85°, s6 and s7 at the back).
    proximity_max : int
        Reading of a proximity sensor at contact (1023: 10 bits); 0 means nothing in range.
    camera : LineCameraSpec
        The line camera (:mod:`linescan.cameras`); ``n_pixels``, ``fov`` and ``grey_levels`` read
        it.
    """

    body_radius: float
    wheel_base: float
    max_wheel_speed: float
    pulse_length: float
    control_period: float
    proximity_angles: tuple[float, ...]
    proximity_max: int
    camera: LineCameraSpec

    @property
    def n_proximity(self) -> int:
        """Number of infra-red proximity sensors."""
        return len(self.proximity_angles)

    @property
    def n_pixels(self) -> int:
        """Pixels of the line camera."""
        return self.camera.n_pixels

    @property
    def fov(self) -> float:
        """Horizontal field of view of the line camera, radians."""
        return self.camera.fov

    @property
    def grey_levels(self) -> int:
        """Grey levels of a pixel (values 0 .. grey_levels - 1)."""
        return self.camera.grey_levels


@dataclass(frozen=True, eq=False)
class Observation:
    """What the robots' sensors report at one control step, batched over B robots.

    Attributes
    ----------
    time : float
        Seconds since the platform started (its own clock: simulated or wall time).
    scanline : numpy.ndarray of uint8, shape (B, n_pixels)
        The camera's grey levels.
    proximity : numpy.ndarray of int16, shape (B, n_proximity)
        Infra-red proximity readings, 0 (nothing in range) .. ``proximity_max`` (contact).
    encoders : numpy.ndarray of int64, shape (B, 2)
        Left and right wheel position counters, in encoder pulses since the platform started.
    placement : numpy.ndarray of float, shape (B, 3)
        ``(x, y, θ)`` where a robot was just placed, in its attack frame (see
        :class:`PitchDescription`): at the first observation and at every kick-off after a goal;
        a row of NaN for a robot that was not placed since the last observation. A controller
        resets its odometry pose to a finite row.
    """

    time: float
    scanline: np.ndarray
    proximity: np.ndarray
    encoders: np.ndarray
    placement: np.ndarray

    def __len__(self) -> int:
        return int(self.scanline.shape[0])

    def take(self, robots: np.ndarray) -> Observation:
        """The observation of some of the robots (one team's), at the same time.

        Parameters
        ----------
        robots : numpy.ndarray of int, shape (R,)
            Rows to keep, in the order to keep them.
        """
        return Observation(
            time=self.time,
            scanline=self.scanline[robots],
            proximity=self.proximity[robots],
            encoders=self.encoders[robots],
            placement=self.placement[robots],
        )


@dataclass(frozen=True, eq=False)
class MotionRequest:
    """What a controller asks of the wheels, batched over B robots.

    Attributes
    ----------
    wheel_speeds : numpy.ndarray of float, shape (B, 2)
        Left and right wheel speeds, m/s; a platform clips them to ``±max_wheel_speed``.
    """

    wheel_speeds: np.ndarray

    def __len__(self) -> int:
        return int(self.wheel_speeds.shape[0])

    @classmethod
    def stop(cls, n_robots: int = 1) -> MotionRequest:
        """Both wheels still, for ``n_robots`` robots."""
        return cls(np.zeros((n_robots, 2)))

    def checked(self, n_robots: int, max_wheel_speed: float) -> np.ndarray:
        """The wheel speeds as a float array of shape (n_robots, 2), clipped to the robot's limit.

        Raises
        ------
        InputError
            On a wrong shape or a NaN or infinite speed.
        """
        speeds = np.asarray(self.wheel_speeds, dtype=np.float64)
        if speeds.shape == (2,) and n_robots == 1:
            speeds = speeds[np.newaxis, :]
        if speeds.shape != (n_robots, 2):
            raise InputError(
                f"wheel_speeds must have shape ({n_robots}, 2) for {n_robots} robot(s); "
                f"got shape {speeds.shape}"
            )
        if not np.all(np.isfinite(speeds)):
            bad = int(np.argwhere(~np.isfinite(speeds))[0, 0])
            raise InputError(f"wheel_speeds contain NaN or infinity (robot {bad})")
        return np.clip(speeds, -max_wheel_speed, max_wheel_speed)


class Platform(ABC):
    """A batch of robots a controller drives, simulated or real.

    The control loop (:class:`linescan.control.loop.ControlLoop`) is the same on every
    platform: it asks :meth:`observe` once, then :meth:`step` with each request.

    Subclasses set :attr:`description` and :attr:`pitch` and implement :meth:`observe`,
    :meth:`step` and, where they hold resources (a serial port), :meth:`close`. A platform is a
    context manager.
    """

    #: The nominal numbers of the robots this platform drives.
    description: RobotDescription
    #: The pitch the robots play on, as the rules give it.
    pitch: PitchDescription

    @property
    @abstractmethod
    def n_robots(self) -> int:
        """Number of robots B driven at once."""

    @abstractmethod
    def observe(self) -> Observation:
        """The latest observation, without moving time on."""

    @abstractmethod
    def step(self, request: MotionRequest) -> Observation:
        """Drive the wheels at the requested speeds for one control period; the new observation.

        Parameters
        ----------
        request : MotionRequest
            Wheel speeds of shape (n_robots, 2) in m/s, clipped to ``±max_wheel_speed``.

        Raises
        ------
        InputError
            On a request of the wrong shape or with a NaN or infinite speed.
        """

    def close(self) -> None:  # noqa: B027 (optional: most platforms hold nothing)
        """Stop the robots and release what the platform holds (default: nothing to release)."""

    def __enter__(self) -> Platform:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
