"""Every number of the simulated world, one frozen dataclass per concern.

The values and their sources (FIRA KheperaSot Law 1, the K213 manual, the Webots
``khepera_k213`` world and Khepera model, KiKS, K-Team, the paper) are listed in ``docs/world.md``
("The world in numbers") and ``docs/physics.md``. Functions in :mod:`linescan.world` take a
:class:`WorldSpec` and read their numbers from it; none carries a literal of its own. To simulate
another world, build a spec with
:func:`dataclasses.replace`, e.g.
``replace(DEFAULT_WORLD, camera=replace(DEFAULT_WORLD.camera, height=0.05))``; another line camera
is :func:`world_with_camera`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from dataclasses import field as _field
from functools import cached_property

import numpy as np

from linescan.cameras import K213, LineCameraSpec, as_camera, preset_or_custom
from linescan.labels import Label

__all__ = [
    "DEFAULT_WORLD",
    "BallDynamicsSpec",
    "BallSpec",
    "BodySpec",
    "CameraSpec",
    "ControlSpec",
    "EventSpec",
    "FieldSpec",
    "KickoffSpec",
    "OdometrySpec",
    "ProximitySpec",
    "RobotSpec",
    "SensorSpec",
    "ShadingSpec",
    "WorldSpec",
    "world_with_camera",
]


@dataclass(frozen=True)
class FieldSpec:
    """The KheperaSot field: playing area, cut corners, walls and the two goals.

    Attributes
    ----------
    length, width : float
        Playing area in metres; x ∈ [-length/2, length/2], y ∈ [-width/2, width/2].
    corner_cut : float
        Legs of the triangle each 45° corner wall cuts off.
    wall_height : float
        Height of the walls (taller than the camera: rays never pass over them).
    wall_reflectance : float
        Grey reflectance ρ of the light grey walls.
    goal_width, goal_height, goal_depth : float
        The goal mouth (centred on each end wall) and the depth of the box behind it.
    goal_reflectance : float
        Grey reflectance ρ of the black inside walls (back and sides) of a goal box.
    """

    length: float = 1.050
    width: float = 0.680
    corner_cut: float = 0.050
    wall_height: float = 0.20
    wall_reflectance: float = 0.90
    goal_width: float = 0.30
    goal_height: float = 0.15
    goal_depth: float = 0.07
    goal_reflectance: float = 0.10

    @property
    def half_length(self) -> float:
        """x of the end walls."""
        return self.length / 2.0

    @property
    def half_width(self) -> float:
        """|y| of the side walls."""
        return self.width / 2.0

    @property
    def diagonal_offset(self) -> float:
        """The corner walls are the lines ``|x| + |y| = diagonal_offset``."""
        return self.half_length + self.half_width - self.corner_cut

    @property
    def goal_half_width(self) -> float:
        """|y| of the goal posts."""
        return self.goal_width / 2.0

    @property
    def diagonal_length(self) -> float:
        """Length of the playing area's diagonal (an upper bound of sight lines on the field)."""
        return math.hypot(self.length, self.width)


@dataclass(frozen=True)
class BallSpec:
    """The tennis ball.

    Attributes
    ----------
    diameter : float
        Ball diameter in metres.
    centre_height : float
        Height of its centre above the floor (it rests on the floor).
    reflectance : float
        Grey reflectance ρ of the yellow felt.
    texture_std : float
        Standard deviation of the per-pixel, per-frame multiplicative texture ``1 + std·n``.
    """

    diameter: float = 0.066
    centre_height: float = 0.033
    reflectance: float = 0.75
    texture_std: float = 0.10

    @property
    def radius(self) -> float:
        """Radius of the sphere."""
        return self.diameter / 2.0


@dataclass(frozen=True)
class RobotSpec:
    """The Khepera I robots (the camera carrier and the opponent).

    Attributes
    ----------
    diameter : float
        Body diameter (a cylinder).
    height : float
        Body height of an opponent (taller than the camera).
    reflectance : float
        Grey reflectance ρ of an opponent's body.
    wheel_base, wheel_radius, max_wheel_speed : float
        Differential drive: distance between the wheels, wheel radius, top wheel speed (m/s).
    wall_clearance : float
        Smallest gap between a sampled robot's body and any wall (``docs/data.md``).
    """

    diameter: float = 0.055
    height: float = 0.06
    reflectance: float = 0.35
    wheel_base: float = 0.052
    wheel_radius: float = 0.0075
    max_wheel_speed: float = 0.30
    wall_clearance: float = 0.03

    @property
    def radius(self) -> float:
        """Body radius."""
        return self.diameter / 2.0

    @property
    def max_turn_rate(self) -> float:
        """Fastest turn on the spot, rad/s (wheels at ± top speed)."""
        return 2.0 * self.max_wheel_speed / self.wheel_base


@dataclass(frozen=True)
class CameraSpec:
    """The line camera as mounted on the robot: which camera, and how it is mounted.

    What the scanline's pixels and grey levels mean is the camera's own description,
    :attr:`line` (a :class:`~linescan.cameras.LineCameraSpec`, by default the K213); ``n_pixels``,
    ``fov``, ``grey_levels`` and ``max_level`` read it. The rest is the mounting and the
    exposure. :func:`world_with_camera` puts another line camera on the robot.

    Attributes
    ----------
    line : LineCameraSpec
        The camera (a preset's name or any camera with the three numbers is taken too); it is
        kept as the preset with the same numbers where there is one, else named ``"custom"``.
    height : float
        Height of the optical axis above the floor.
    forward_offset : float
        Distance of the camera ahead of the robot's centre, along the heading.
    exposure_time : float
        Exposure in seconds; a robot turning at ω smears the image over ``|ω|·exposure_time`` rad.
    max_blur_turn_rate : float
        Fastest |ω| (rad/s) the motion-blur model takes; ``render`` refuses faster turns. 45 rad/s
        smears 0.9 rad, which the blur's guard rays (at most one image width a side, which the
        K213 needs whole) still cover, and is far above what a Khepera can do
        (``RobotSpec.max_turn_rate``, ~11.5 rad/s).

    Raises
    ------
    InputError
        On a ``line`` that is no camera (an unknown name, numbers no line camera may have).
    """

    line: LineCameraSpec = K213
    height: float = 0.040
    forward_offset: float = 0.013
    exposure_time: float = 0.020
    max_blur_turn_rate: float = 45.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "line", preset_or_custom(as_camera(self.line)))

    @property
    def n_pixels(self) -> int:
        """Pixels of the scanline (``line.n_pixels``)."""
        return self.line.n_pixels

    @property
    def fov(self) -> float:
        """Horizontal field of view, radians (``line.fov``; the K213's is 36°)."""
        return self.line.fov

    @property
    def grey_levels(self) -> int:
        """Grey levels of a pixel, values 0 .. grey_levels - 1 (``line.grey_levels``)."""
        return self.line.grey_levels

    @property
    def max_level(self) -> int:
        """Highest grey level."""
        return self.line.max_level


@dataclass(frozen=True)
class ShadingSpec:
    """How bright a surface looks: illumination by distance and the surface term.

    ``E(d) = illumination_floor + illumination_amplitude · exp(-d / illumination_decay)``;
    ``S = matte_base + matte_slope · cos α`` for walls, goal and robots and
    ``S = ball_base + ball_slope · cos α`` for the ball.
    """

    illumination_floor: float = 0.45
    illumination_amplitude: float = 0.55
    illumination_decay: float = 0.35
    matte_base: float = 0.85
    matte_slope: float = 0.15
    ball_base: float = 0.55
    ball_slope: float = 0.45


@dataclass(frozen=True)
class SensorSpec:
    """From radiance to grey levels: exposure gain, fixed-pattern noise and read noise.

    Attributes
    ----------
    target_mean : float
        Mean radiance the exposure control aims at.
    gain_exponent : float
        ``g = (target_mean / mean(I)) ** gain_exponent`` (0.5: the iris adapts half-way).
    gain_min, gain_max : float
        Clip of the gain.
    fixed_pattern_std : float
        Each pixel's fixed gain is ``1 + fixed_pattern_std · m_i``, m_i ~ N(0, 1) per camera.
    read_noise_std : float
        Additive Gaussian read noise, in units of full scale (4 grey levels of 255).
    """

    target_mean: float = 0.80
    gain_exponent: float = 0.5
    gain_min: float = 0.8
    gain_max: float = 1.25
    fixed_pattern_std: float = 0.02
    read_noise_std: float = 4.0 / 255.0


@dataclass(frozen=True)
class ControlSpec:
    """The control loop and the physics solver inside one control step.

    The camera frame of a step is exposed over its last ``CameraSpec.exposure_time`` seconds,
    which must be a whole number of sub-steps.

    Attributes
    ----------
    period : float
        Seconds between two control steps (20 Hz).
    substeps : int
        Physics sub-steps per control step (10 ms each by default).
    solver_iterations : int
        Iterations of pymunk's impulse solver per sub-step.
    collision_slop : float
        Overlap (metres) pymunk tolerates between touching shapes; pymunk's default, 0.1, is
        meant for pixels and would be 10 cm here.
    overlap_half_life : float
        Seconds in which pymunk pushes overlapping shapes half apart (a robot that hits a wall
        at full speed is up to one sub-step's travel, 3 mm, inside it); pymunk's default, 10 %
        every 1/60 s, would leave it there for a quarter of a second.
    """

    period: float = 0.05
    substeps: int = 5
    solver_iterations: int = 10
    collision_slop: float = 1e-4
    overlap_half_life: float = 0.01

    @property
    def substep(self) -> float:
        """Length of one physics sub-step, seconds."""
        return self.period / self.substeps


@dataclass(frozen=True)
class BodySpec:
    """The Khepera's body as the physics moves it (the geometry is :class:`RobotSpec`).

    The wheels drive the body through a traction limit: the body is pulled towards the velocity
    the wheels' ground travel gives with at most ``traction · mass · gravity`` newtons (and the
    matching torque ``traction · mass · gravity · wheel_base / 2``).

    Attributes
    ----------
    mass : float
        Body mass, kg.
    max_wheel_acceleration : float
        Fastest change of a wheel's speed, m/s².
    traction : float
        Friction coefficient of the tyres on the carpet (our choice: rubber on felt).
    gravity : float
        m/s².
    restitution : float
        Restitution of a robot against a wall or another robot (a driven robot does not bounce).
    friction : float
        Coulomb friction of the body's side against walls, robots and the ball (pymunk multiplies
        the two shapes' values).
    """

    mass: float = 0.07
    max_wheel_acceleration: float = 2.0
    traction: float = 0.5
    gravity: float = 9.81
    restitution: float = 0.0
    friction: float = 0.5

    @property
    def traction_force(self) -> float:
        """Largest force the wheels put on the body, newtons."""
        return self.traction * self.mass * self.gravity


@dataclass(frozen=True)
class BallDynamicsSpec:
    """How the tennis ball moves (its geometry and looks are :class:`BallSpec`).

    Attributes
    ----------
    mass : float
        kg.
    restitution : float
        Against walls and robots.
    rolling_deceleration : float
        Constant deceleration of a rolling ball, m/s² (rolling resistance on the felt).
    stop_speed : float
        Below this speed (m/s) the ball stops.
    friction : float
        Coulomb friction of the ball's felt against walls and robots (multiplied with theirs).
    wall_friction : float
        Friction of the walls (multiplied with the ball's or the robot's).
    """

    mass: float = 0.057
    restitution: float = 0.6
    rolling_deceleration: float = 0.3
    stop_speed: float = 0.005
    friction: float = 0.2
    wall_friction: float = 0.5


@dataclass(frozen=True)
class OdometrySpec:
    """Wheel encoders and wheel slip.

    Attributes
    ----------
    pulse_length : float
        Wheel travel of one encoder pulse, metres (1/12 mm).
    slip_std : float
        Each step, each wheel's ground travel is its commanded travel × (1 + N(0, slip_std²)).
    pushed_travel : float
        Share of the commanded travel the wheels give the body while it pushes against a wall or
        a robot (the rest slips).
    """

    pulse_length: float = 1.0 / 12000.0
    slip_std: float = 0.02
    pushed_travel: float = 0.30


@dataclass(frozen=True)
class ProximitySpec:
    """The eight infra-red proximity sensors (Webots' Khepera model).

    Attributes
    ----------
    angles : tuple of float
        Direction of each sensor from the heading, radians, counter-clockwise positive.
    mounts : tuple of (float, float)
        Each sensor's position ahead of and to the left of the robot's centre, metres.
    max_reading : int
        Reading at contact (10 bits).
    range : float
        Distance at which the reading has fallen linearly to 0, metres.
    noise_std : float
        Gaussian noise as a share of the reading.
    """

    angles: tuple[float, ...] = tuple(
        math.radians(a) for a in (85.0, 45.0, 0.0, 0.0, -45.0, -85.0, 180.0, 180.0)
    )
    mounts: tuple[tuple[float, float], ...] = (
        (0.012, 0.0245),
        (0.021, 0.0185),
        (0.027, 0.0075),
        (0.027, -0.0075),
        (0.021, -0.0185),
        (0.012, -0.0245),
        (-0.026, -0.009),
        (-0.026, 0.009),
    )
    max_reading: int = 1023
    range: float = 0.05
    noise_std: float = 0.01

    @property
    def n_sensors(self) -> int:
        """Number of sensors."""
        return len(self.angles)


@dataclass(frozen=True)
class KickoffSpec:
    """Where a kick-off puts the robots, in each robot's attack frame (+x towards its target).

    The numbers of the rules' kick-off (:func:`linescan.world.rules.kickoff_scene`, the law
    itself): the ball on the centre mark and each robot on its own half, facing the goal it
    attacks, ``x`` uniform in ``[-max_back, -min_back]``, ``y`` uniform in
    ``[-half_spread, half_spread]``, heading uniform in ``[-heading_jitter, heading_jitter]``.

    Attributes
    ----------
    min_back, max_back : float
        Range of the distance behind the centre line, metres.
    half_spread : float
        Half the range of y, metres.
    heading_jitter : float
        Largest deviation of the heading from straight at the attacked goal, radians.
    """

    min_back: float = 0.10
    max_back: float = 0.30
    half_spread: float = 0.15
    heading_jitter: float = 0.2


@dataclass(frozen=True)
class EventSpec:
    """Definitions of the events counted for evaluation.

    A robot is *stuck* during a control step when its wheels are commanded to drive (the mean of
    the two commanded wheel speeds is at least ``stuck_speed`` in magnitude) but its centre moves
    less than ``stuck_share`` of the commanded travel; *time stuck* adds up the steps of every run
    of stuck steps longer than ``stuck_after`` seconds (the whole run).

    Attributes
    ----------
    stuck_speed : float
        m/s.
    stuck_share : float
        Share of the commanded travel below which the body counts as not moving.
    stuck_after : float
        Seconds a run must last to count.
    """

    stuck_speed: float = 0.03
    stuck_share: float = 0.1
    stuck_after: float = 1.0


@dataclass(frozen=True)
class WorldSpec:
    """The whole scene, camera, physics and the robot's other sensors: one spec per concern."""

    field: FieldSpec = _field(default_factory=FieldSpec)
    ball: BallSpec = _field(default_factory=BallSpec)
    robot: RobotSpec = _field(default_factory=RobotSpec)
    camera: CameraSpec = _field(default_factory=CameraSpec)
    shading: ShadingSpec = _field(default_factory=ShadingSpec)
    sensor: SensorSpec = _field(default_factory=SensorSpec)
    control: ControlSpec = _field(default_factory=ControlSpec)
    body: BodySpec = _field(default_factory=BodySpec)
    ball_dynamics: BallDynamicsSpec = _field(default_factory=BallDynamicsSpec)
    odometry: OdometrySpec = _field(default_factory=OdometrySpec)
    proximity: ProximitySpec = _field(default_factory=ProximitySpec)
    kickoff: KickoffSpec = _field(default_factory=KickoffSpec)
    events: EventSpec = _field(default_factory=EventSpec)

    def __hash__(self) -> int:
        # Computed once: functions cache on the spec, and hashing thirteen nested specs at
        # every call would cost more than a one-frame render's arithmetic.
        return self._hash

    @cached_property
    def _hash(self) -> int:
        return hash(tuple(getattr(self, spec.name) for spec in fields(self)))

    def __getstate__(self) -> dict:
        # A hash is only valid in the process that computed it.
        state = dict(self.__dict__)
        state.pop("_hash", None)
        return state

    @property
    def ball_slice_radius(self) -> float:
        """Radius of the ball's horizontal slice at the camera's height (≈ 0.0322 m)."""
        dz = self.camera.height - self.ball.centre_height
        return math.sqrt(max(self.ball.radius**2 - dz**2, 0.0))

    @property
    def reflectance(self) -> np.ndarray:
        """Grey reflectance ρ indexed by :class:`~linescan.labels.Label` code, shape (4,)."""
        table = np.empty(len(Label))
        table[Label.WALL] = self.field.wall_reflectance
        table[Label.BALL] = self.ball.reflectance
        table[Label.GOAL] = self.field.goal_reflectance
        table[Label.ROBOT] = self.robot.reflectance
        return table

    @property
    def max_sight_distance(self) -> float:
        """No ray travels further than this: the field's diagonal plus a goal box's depth."""
        return self.field.diagonal_length + self.field.goal_depth


def world_with_camera(camera: object, world: WorldSpec | None = None) -> WorldSpec:
    """The world with another line camera on the robot (its height, offset and exposure kept).

    Parameters
    ----------
    camera : LineCameraSpec or str
        The camera, or a preset's name (:data:`linescan.cameras.CAMERAS`).
    world : WorldSpec, optional
        The world to change (default :data:`DEFAULT_WORLD`).

    Raises
    ------
    InputError
        On an unknown camera name.
    """
    world = DEFAULT_WORLD if world is None else world
    return replace(world, camera=replace(world.camera, line=as_camera(camera)))


#: The default world (``docs/world.md``, "The world in numbers"; ``docs/physics.md``).
DEFAULT_WORLD = WorldSpec()
