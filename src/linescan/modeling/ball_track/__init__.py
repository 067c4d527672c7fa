"""The ball tracked across frames: a Kalman filter over bearing and distance, moved by odometry.

Each robot keeps a state ``(bearing, bearing rate, distance, distance rate)`` of the ball relative
to its camera, and its covariance. One step of :class:`BallTracker`:

1. **Ego-motion.** The wheel encoders say how the robot moved since the last frame: it turned by
   ``Δθ = (d_r − d_l) / wheel_base`` and its centre moved along the chord of that arc. The ball's
   believed point is moved into the new camera frame exactly (a rigid transform; the camera sits
   ``camera_offset`` ahead of the centre, so a turn also shifts near balls), and a ball the robot
   drives into is pushed ahead of its body, not passed through; the odometry's own error (wheel
   slip) is added to the covariance.
2. **The ball's own motion.** A constant-rate model: bearing and distance drift by their rates
   over the period, with white-acceleration process noise (the ball rolls and is pushed).
3. **Measurement.** The percept's ball extent gives a bearing and a distance
   (:func:`~linescan.modeling.ball.ball_in_view`; a ball cut by the image border gives its
   distance only as a bound, so it is trusted less, and so is a ball smeared by a fast turn).
   The image is taken ``image_lag`` before the encoder reading (mid-exposure), so the bearing
   is moved by the turn since; what the track says about the image (centre, extent, in view)
   is moved back.
4. **Gating.** The measurement updates the track only when its Mahalanobis distance to the
   prediction lies inside a χ² gate. A measurement outside the gate of a confirmed track is
   refused and kept as a candidate (moved by odometry like the track); only ``confirm_hits``
   consecutive refusals, each inside the gate of the one before, restart the track on the new
   ball (confirmed at once), so neither one false ball nor a run of different ones captures it.
   A new track is *tentative* until ``confirm_hits`` gated measurements confirm it. A track
   whose bearing deviation exceeds ``gate_bearing_sd`` takes in no measurement (its gate would
   take in false balls): the next ball seen starts a new track.
5. **Bookkeeping.** A confirmed track whose prediction lies in the field of view but that has
   gone ``coast_frames`` frames without a measurement is no longer believed in view; one that
   leaves the field of view remembers on which side and when (also after it is dropped as too
   uncertain or too old); one that grows too uncertain, or
   meets odd input (a NaN, an encoder jump no wheel can make, time running backwards), is reset,
   and the reset is reported. The output is never NaN.

Bearing and distance are filtered as two independent two-state filters (their coupling through
the ego-motion is small against the noise and is left to the process noise). One step is one
compiled loop over the B robots (numba; the same code runs as Python where numba is missing),
so that one robot's frame costs microseconds, not the overhead of dozens of tiny array calls.

The package, one job a module:

* :mod:`~linescan.modeling.ball_track.config` — :class:`BallTrackConfig` (every number, its
  default and its check), :class:`TrackStatus`, :class:`Side`;
* :mod:`~linescan.modeling.ball_track.layout` — the names of the kernel's state, counters,
  outputs and parameters, each written once, and the parameter vector;
* :mod:`~linescan.modeling.ball_track.kernel` — the compiled kernel, one function a step;
* :mod:`~linescan.modeling.ball_track.tracker` — :class:`BallTracker` and its answer,
  :class:`BallTrack`.
"""

from linescan.modeling.ball_track.config import (
    DEFAULT_BALL_TRACK,
    BallTrackConfig,
    Side,
    TrackStatus,
)
from linescan.modeling.ball_track.tracker import BallTrack, BallTracker

__all__ = [
    "DEFAULT_BALL_TRACK",
    "BallTrack",
    "BallTrackConfig",
    "BallTracker",
    "Side",
    "TrackStatus",
]
