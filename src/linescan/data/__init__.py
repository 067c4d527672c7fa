"""linescan.data: labelled frame sets, the paper's data-set protocols, and their files."""

from linescan.data.frames import OPTIONAL_ARRAYS, FrameSet
from linescan.data.io import (
    load_frames,
    load_labels_csv,
    load_npz,
    load_scanlines_csv,
    save_csv,
    save_npz,
)

__all__ = [
    "OPTIONAL_ARRAYS",
    "FrameSet",
    "load_frames",
    "load_labels_csv",
    "load_npz",
    "load_scanlines_csv",
    "save_csv",
    "save_npz",
]
