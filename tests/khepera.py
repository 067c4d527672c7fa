"""A Khepera I as a controller knows it, and the KheperaSot pitch, for behaviour tests."""

from __future__ import annotations

import math

import numpy as np

from linescan.cameras import LineCameraSpec
from linescan.representations.robot import Observation, PitchDescription, RobotDescription

KHEPERA = RobotDescription(
    body_radius=0.0275,
    wheel_base=0.052,
    max_wheel_speed=0.30,
    pulse_length=1.0 / 12000.0,
    control_period=0.05,
    proximity_angles=tuple(math.radians(a) for a in (85, 45, 0, 0, -45, -85, 180, 180)),
    proximity_max=1023,
    camera=LineCameraSpec(n_pixels=64, fov=math.radians(36.0), grey_levels=256),
)

PITCH = PitchDescription(length=1.050, width=0.680, goal_width=0.30, corner_cut=0.050)


def observation(
    n_robots: int = 1,
    time: float = 0.0,
    encoders: object = None,
    placement: object = None,
    proximity: object = None,
) -> Observation:
    """An observation of ``n_robots`` robots; grey scanlines, nothing near, no placement."""
    return Observation(
        time=time,
        scanline=np.full((n_robots, 64), 180, dtype=np.uint8),
        proximity=(
            np.zeros((n_robots, 8), dtype=np.int16)
            if proximity is None
            else np.asarray(proximity, dtype=np.int16).reshape(n_robots, 8)
        ),
        encoders=(
            np.zeros((n_robots, 2), dtype=np.int64)
            if encoders is None
            else np.asarray(encoders, dtype=np.int64).reshape(n_robots, 2)
        ),
        placement=(
            np.full((n_robots, 3), np.nan)
            if placement is None
            else np.asarray(placement, dtype=float).reshape(n_robots, 3)
        ),
    )
