"""linescan.evaluation: the benchmark's metrics, Wilson intervals and figures over seeds."""

from linescan.evaluation.metrics import (
    CLASS_NAMES,
    LOCATION_TOLERANCE,
    METRIC_NAMES,
    FrameScores,
    Metric,
    evaluate,
    score_frames,
    summarise,
)
from linescan.evaluation.stats import CONFIDENCE, MeanSd, mean_sd, wilson_interval

__all__ = [
    "CLASS_NAMES",
    "CONFIDENCE",
    "LOCATION_TOLERANCE",
    "METRIC_NAMES",
    "FrameScores",
    "MeanSd",
    "Metric",
    "evaluate",
    "mean_sd",
    "score_frames",
    "summarise",
    "wilson_interval",
]
