"""The simulated KheperaSot world and the K213 one-dimensional camera.

:mod:`~linescan.world.config` holds every number of the scene (``docs/world.md``);
:mod:`~linescan.world.camera` the pinhole geometry; :mod:`~linescan.world.geometry` the
vectorised ray casting and pose sampling; :mod:`~linescan.world.render` the image chain from
radiance to grey levels; :mod:`~linescan.world.physics` the rigid-body matches (pymunk, imported
on demand) and :mod:`~linescan.world.sensors` the infra-red proximity sensors and encoders.
"""

from linescan.world.camera import angle_to_pixel, camera_position, pixel_angles, pixel_edges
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
from linescan.world.geometry import disc_fits, field_contains, goal_box_contains, opponent_fits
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
    "angle_to_pixel",
    "camera_position",
    "clamp_to_contact",
    "disc_fits",
    "field_contains",
    "fixed_pattern",
    "goal_box_contains",
    "illumination",
    "opponent_fits",
    "pixel_angles",
    "pixel_edges",
    "points_ahead",
    "render",
    "sample_ball_positions",
    "sample_robot_poses",
    "surface_term",
    "trace",
    "world_with_camera",
]
