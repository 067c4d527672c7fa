"""linescan.data: labelled frame sets, the paper's data-set protocols, and their files.

:mod:`~linescan.data.frames` holds the frame set, :mod:`~linescan.data.protocols` the paper's
sets (drawn and rendered by :mod:`~linescan.data.scenes`); :mod:`~linescan.data.io` reads their
files, whole or a block of frames at a time, and :mod:`~linescan.data.writing` writes them
(archives a block at a time through :mod:`~linescan.data.npz_stream`).
"""

from linescan.data.frames import OPTIONAL_ARRAYS, FrameSet
from linescan.data.io import (
    iter_frames,
    load_frames,
    load_labels_csv,
    load_npz,
    load_scanlines_csv,
    save_csv,
    save_npz,
)
from linescan.data.protocols import (
    OPPONENT_TEST_MIX,
    PAPER_TEST_MIX,
    PAPER_TRAIN_SPEC,
    PROTOCOLS,
    PaperTestMix,
    PaperTrainSpec,
    large_test,
    opponent_test,
    paper_test,
    paper_train,
)

__all__ = [
    "OPPONENT_TEST_MIX",
    "OPTIONAL_ARRAYS",
    "PAPER_TEST_MIX",
    "PAPER_TRAIN_SPEC",
    "PROTOCOLS",
    "FrameSet",
    "PaperTestMix",
    "PaperTrainSpec",
    "iter_frames",
    "large_test",
    "load_frames",
    "load_labels_csv",
    "load_npz",
    "load_scanlines_csv",
    "opponent_test",
    "paper_test",
    "paper_train",
    "save_csv",
    "save_npz",
]
