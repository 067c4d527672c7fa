"""A tracking recogniser: a single-frame recogniser whose doubtful frames the ball track decides.

:class:`TrackingRecogniser` wraps any recogniser. It labels every frame of a sequence with the
inner recogniser (batched, as usual), then walks the episodes forward in time, all episodes side
by side, with a :class:`~linescan.modeling.ball_track.BallTracker` per episode. At each frame the
track's prediction (from the previous frames and the odometry since) decides three doubtful
cases:

* **a false ball** — the inner recogniser reports a ball outside the gate of a confirmed track:
  the track refuses it, and so does the percept (its pixels become wall), unless the refusals
  persist long enough to restart the track (:attr:`BallTrackConfig.confirm_hits`);
* **a new ball** — a ball is reported at once while the robot turns at most
  ``steady_turn_rate`` (by the encoders: little blur, the single frame is reliable); turning
  faster, only where a track confirmed before the frame takes it in and stays confirmed
  (``report_tentative`` reports every ball the track does not refuse);
* **a missed ball** — no ball reported, but a confirmed track predicts it in view: the edge
  region under the predicted centre is taken as the ball when its width agrees with the
  predicted one and it is not as dark as the goal (a ball smeared by a fast turn, or a weak
  region labelled wall); failing such a region, the predicted extent itself is reported while
  the track coasts (``coast_frames``), unless the inner recogniser sees an opponent there.

An inner recogniser may say how sure it is of its ball through an optional hook,
``predict_with_ball_probability`` (:func:`inner_answer`; ``pixelnet`` and ``neuro-fuzzy`` have
it): a steady robot's first sighting it doubts (``steady_evidence``) then waits for a confirmed
track, and, if asked (``sure_evidence``), a ball it is sure of is reported whatever the track
says. Without the hook the tracker decides from the frames alone.

The result is an ordinary :class:`~linescan.representations.percept.Percept` per frame, so every
metric of the benchmark applies unchanged.

The package, one job a module: :mod:`~linescan.modeling.tracking.config` (how the doubtful
frames are decided, :class:`TrackingConfig`), :mod:`~linescan.modeling.tracking.decide` (the walk
over the episodes with the track), :mod:`~linescan.modeling.tracking.recogniser`
(:class:`TrackingRecogniser`, :func:`inner_answer`). Each frame's turn rate comes from the
encoders by :func:`~linescan.modeling.odometry.encoder_turn_rates`.
"""

from linescan.modeling.tracking.config import (
    DEFAULT_TRACKING,
    MOTION_TRACKING,
    TrackingConfig,
    tracking_config_for,
)
from linescan.modeling.tracking.decide import decide_sequence, episode_grid
from linescan.modeling.tracking.recogniser import TrackedSequence, TrackingRecogniser, inner_answer

__all__ = [
    "DEFAULT_TRACKING",
    "MOTION_TRACKING",
    "TrackedSequence",
    "TrackingConfig",
    "TrackingRecogniser",
    "decide_sequence",
    "episode_grid",
    "inner_answer",
    "tracking_config_for",
]
