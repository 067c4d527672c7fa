"""The simulated KheperaSot world and the line camera on its robot (by default the K213).

- :mod:`~linescan.world.config`: every number of the scene, one frozen spec per concern
  (``docs/world.md``), the camera as mounted (:class:`CameraSpec`: a
  :class:`~linescan.cameras.LineCameraSpec` and its mounting) included;
- :mod:`~linescan.world.camera`: where the camera is for a robot pose;
- :mod:`~linescan.world.geometry`: the field's regions and walls;
- :mod:`~linescan.world.sampling`: random robot poses and ball positions;
- :mod:`~linescan.world.scene`: the checks of a scene handed in, and bodies clamped to contact;
- :mod:`~linescan.world.rays`: the vectorised ray caster (:func:`trace`);
- :mod:`~linescan.world.render`: the image chain from radiance to grey levels;
- :mod:`~linescan.world.physics`: the rigid-body matches (pymunk, imported on demand);
- :mod:`~linescan.world.rules`: the laws of the game (kick-off, goal, own goal, conceded);
- :mod:`~linescan.world.sensors`: the infra-red proximity sensors and the encoders.

"""

from linescan.world.camera import camera_position
from linescan.world.config import (
    DEFAULT_WORLD,
    BallDynamicsSpec,
    BallSpec,
    BodySpec,
    CameraSpec,
    ControlSpec,
    EventSpec,
    FieldSpec,
    KickoffSpec,
    OdometrySpec,
    ProximitySpec,
    RobotSpec,
    SensorSpec,
    ShadingSpec,
    WorldSpec,
    world_with_camera,
)
from linescan.world.geometry import (
    disc_fits,
    field_contains,
    goal_box_contains,
    opponent_fits,
    outline_contains,
)
from linescan.world.rays import Trace, trace
from linescan.world.render import Rendering, fixed_pattern, illumination, render, surface_term
from linescan.world.sampling import points_ahead, sample_ball_positions, sample_robot_poses
from linescan.world.scene import clamp_to_contact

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
    "Rendering",
    "RobotSpec",
    "SensorSpec",
    "ShadingSpec",
    "Trace",
    "WorldSpec",
    "camera_position",
    "clamp_to_contact",
    "disc_fits",
    "field_contains",
    "fixed_pattern",
    "goal_box_contains",
    "illumination",
    "opponent_fits",
    "outline_contains",
    "points_ahead",
    "render",
    "sample_ball_positions",
    "sample_robot_poses",
    "surface_term",
    "trace",
    "world_with_camera",
]
