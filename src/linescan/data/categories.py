"""A set's ``meta["categories"]`` (each frame's scene kind) as an archive stores it.

A list of up to :data:`COMPACT_CATEGORIES` names is stored as it is, so every file of those
sizes keeps its bytes. A longer one, a set written in blocks, is stored as ``{"kinds": [the
names, in order of first use], "codes": base64 of one byte a frame}``: about 1.3 bytes a frame
of JSON instead of a string each, which a reader of blocks can cut to a block without making a
string a frame of the whole set. Loading gives the list back (:func:`expand`).
"""

from __future__ import annotations

import base64
import binascii
from pathlib import Path

import numpy as np

from linescan.errors import DataFileError

__all__ = ["COMPACT_CATEGORIES", "compact", "decode", "expand"]

#: The most frames whose ``categories`` are stored as a list of names.
COMPACT_CATEGORIES = 50_000

_FORM = "a list of names, or {'kinds': [names], 'codes': base64 of one byte a frame}"


def compact(meta: dict) -> dict:
    """``meta`` as an archive stores it: ``categories`` coded when longer than
    :data:`COMPACT_CATEGORIES` (and of at most 256 kinds of name), else as it is."""
    names = meta.get("categories")
    if not isinstance(names, list) or len(names) <= COMPACT_CATEGORIES:
        return meta
    if not all(isinstance(name, str) for name in names):
        return meta
    kinds = list(dict.fromkeys(names))
    if len(kinds) > 256:
        return meta
    index = {kind: code for code, kind in enumerate(kinds)}
    codes = np.fromiter((index[name] for name in names), dtype=np.uint8, count=len(names))
    text = base64.b64encode(codes.tobytes()).decode("ascii")
    return {**meta, "categories": {"kinds": kinds, "codes": text}}


def decode(meta: dict, path: str | Path) -> tuple[list[str], np.ndarray] | None:
    """The kinds and each frame's code of a coded ``categories``; None for any other.

    Raises
    ------
    DataFileError
        For a coded ``categories`` of other keys, kinds that are not names, codes that are not
        base64 or that name no kind.
    """
    stored = meta.get("categories")
    if not isinstance(stored, dict):
        return None
    kinds, text = stored.get("kinds"), stored.get("codes")
    well_formed = set(stored) == {"kinds", "codes"} and isinstance(text, str)
    if not well_formed or not isinstance(kinds, list) or not all(isinstance(k, str) for k in kinds):
        raise DataFileError(path, f"meta categories must be {_FORM}")
    try:
        codes = np.frombuffer(base64.b64decode(text, validate=True), dtype=np.uint8)
    except (binascii.Error, ValueError):
        raise DataFileError(path, "meta categories codes are not base64") from None
    if codes.size and int(codes.max()) >= len(kinds):
        raise DataFileError(
            path, f"meta categories codes name kind {int(codes.max())} of {len(kinds)} kinds"
        )
    return kinds, codes


def expand(meta: dict, path: str | Path) -> dict:
    """``meta`` with a coded ``categories`` given back as its list of names."""
    coded = decode(meta, path)
    if coded is None:
        return meta
    kinds, codes = coded
    return {**meta, "categories": [kinds[code] for code in codes.tolist()]}
