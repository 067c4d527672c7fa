"""The float knife-edge: how many frames change labels when uint8 grey levels are given as floats.

Run::

    python benchmarks/float_levels.py

Every method is fitted on paper-train (seed 0) and labels large-test (seed 7, 2,000 frames) four
ways: as uint8 levels, as float16 and float32 ``level / 255`` and as float64 ``level * (1 /
255)``. Printed for each method and float form: the percentage of frames whose labels (or, for
the neural network, the ball-seen answer) differ from the uint8 answer, without and with the
rounding to the nearest grey level that ``linescan.validation.as_scanlines`` does
(:func:`linescan.validation.round_to_grey_levels`).
"""

from __future__ import annotations

import numpy as np

import linescan.validation as validation
from linescan.data.protocols import large_test, paper_train
from linescan.perception.registry import RECOGNISERS, make_recogniser


def changed_percent(reference, percept) -> float:
    """Frames whose answer differs, in percent."""
    if reference.labels is not None:
        return float((percept.labels != reference.labels).any(axis=1).mean() * 100)
    return float((percept.ball_seen != reference.ball_seen).mean() * 100)


def main() -> None:
    test, train = large_test(7, n=2000), paper_train(0)
    levels = test.scanlines
    forms = {
        "float16 /255": (levels / 255).astype(np.float16),
        "float32 /255": (levels / np.float32(255)).astype(np.float32),
        "x*(1/255)": levels * (1 / 255),
    }
    rounding = validation.round_to_grey_levels
    print(
        f"{'method':16s}"
        + "".join(f"{f + ' ' + m:>26s}" for m in ("raw", "rounded") for f in forms)
    )
    for name in RECOGNISERS:
        recogniser = make_recogniser(name).fit(train.scanlines, train.labels)
        reference = recogniser.predict(levels)
        cells = []
        for rounded in (False, True):
            validation.round_to_grey_levels = rounding if rounded else (lambda values, top: values)
            for values in forms.values():
                cells.append(changed_percent(reference, recogniser.predict(values)))
        validation.round_to_grey_levels = rounding
        print(f"{name:16s}" + "".join(f"{c:25.2f}%" for c in cells))


if __name__ == "__main__":
    main()
