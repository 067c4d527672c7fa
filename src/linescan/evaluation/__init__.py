"""linescan.evaluation: the benchmark's metrics, Wilson intervals and figures over seeds, and the
robustness study."""

from linescan.evaluation.benchmark import (
    PAPER_TABLE2,
    BenchmarkConfig,
    BenchmarkResult,
    Record,
    predict_set,
    run_benchmark,
    score_set,
)
from linescan.evaluation.metrics import (
    CLASS_NAMES,
    FAILURE_METRIC_NAMES,
    LOCATION_TOLERANCE,
    METRIC_NAMES,
    FrameScores,
    Metric,
    evaluate,
    failure_modes,
    score_frames,
    summarise,
)
from linescan.evaluation.robustness import (
    WORLD_CHANGES,
    RobustnessConfig,
    RobustnessResult,
    WorldChange,
    run_robustness,
)
from linescan.evaluation.stats import (
    CONFIDENCE,
    MeanSd,
    mean_sd,
    median_interval,
    paired_loss,
    wilson_interval,
)

__all__ = [
    "CLASS_NAMES",
    "CONFIDENCE",
    "FAILURE_METRIC_NAMES",
    "LOCATION_TOLERANCE",
    "METRIC_NAMES",
    "PAPER_TABLE2",
    "WORLD_CHANGES",
    "BenchmarkConfig",
    "BenchmarkResult",
    "FrameScores",
    "MeanSd",
    "Metric",
    "Record",
    "RobustnessConfig",
    "RobustnessResult",
    "WorldChange",
    "evaluate",
    "failure_modes",
    "mean_sd",
    "median_interval",
    "paired_loss",
    "predict_set",
    "run_benchmark",
    "run_robustness",
    "score_frames",
    "score_set",
    "summarise",
    "wilson_interval",
]
