"""Every data set linescan generates, by the name the command line gives it.

The still-frame protocols of the paper are drawn scene by scene (:mod:`linescan.data.protocols`);
the ``episodes`` sequences are a robot's frames while it plays (:mod:`linescan.play.episodes`).

A test set of more than :data:`BLOCK_FRAMES` frames is drawn in blocks of that many
(:func:`generate_blocks`), so that memory holds one block whatever the set's size: block ``k``
is the protocol's set of its own seed, :func:`block_seed` ``(seed, k)``. The blocks are fixed
by the set's size alone, so the same seed and size give the same frames whoever reads or
writes them in whatever pieces; a set of at most :data:`BLOCK_FRAMES` frames is the one
block of the seed itself, the set drawn before blocks existed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace

import numpy as np

from linescan.data.frames import FrameSet
from linescan.data.protocols import DEFAULT_MIXES, PROTOCOLS
from linescan.errors import InputError
from linescan.play.episodes import episodes
from linescan.validation import as_count, as_seed

__all__ = [
    "BLOCK_FRAMES",
    "BLOCK_STREAM",
    "DATA_SETS",
    "block_seed",
    "generate",
    "generate_blocks",
    "joined_meta",
]

#: Data-set names (as on the command line) and their generators.
DATA_SETS: dict[str, Callable[..., FrameSet]] = {**PROTOCOLS, "episodes": episodes}

#: Frames of one block of a larger test set (about 0.2 GB of memory while it is drawn).
BLOCK_FRAMES = 50_000

#: Block ``k`` of a set of seed ``s`` is seeded from ``SeedSequence(s, spawn_key=(BLOCK_STREAM,
#: k))`` (:func:`block_seed`).
BLOCK_STREAM = 0x424C4F43


def generate(
    protocol: str, seed: int = 0, *, opponents: float | None = None, **kwargs: object
) -> FrameSet:
    """Generate a data set by protocol name.

    Parameters
    ----------
    protocol : {"paper-train", "paper-test", "large-test", "opponent-test", "episodes"}
        Which set.
    seed : int
        Seeds every draw.
    opponents : float, optional
        Fraction of frames with an opponent robot, replacing that of the protocol's mix (or of
        the ``mix`` given); test protocols only.
    **kwargs
        Passed to the generator (``n``, ``camera_seed``, ``mix``, ...). A test set of more
        than :data:`BLOCK_FRAMES` frames is drawn in blocks (:func:`generate_blocks`) and
        joined.

    Raises
    ------
    InputError
        On an unknown protocol, opponents asked of ``paper-train`` (the paper's training
        scenes have none), or a fraction outside [0, 1].
    """
    if protocol not in DATA_SETS:
        raise InputError(f"unknown protocol {protocol!r}; known: {', '.join(DATA_SETS)}")
    if opponents is not None:
        if protocol not in DEFAULT_MIXES:
            why = (
                "its EpisodeSpec.opponent_share sets them"
                if protocol == "episodes"
                else "the paper's training scenes have none"
            )
            raise InputError(
                f"{protocol} takes no opponents ({why}); test protocols do:"
                f" {', '.join(DEFAULT_MIXES)}"
            )
        mix = kwargs.get("mix", DEFAULT_MIXES[protocol])
        kwargs["mix"] = replace(mix, opponents=opponents)
    if _blocked(protocol, kwargs):
        parts = list(generate_blocks(protocol, seed, **kwargs))
        return FrameSet.concat(parts, meta=joined_meta([p.meta for p in parts]))
    return DATA_SETS[protocol](seed, **kwargs)


def block_seed(seed: int, index: int) -> int:
    """The seed of block ``index`` of a set of seed ``seed``: 63 bits of
    ``SeedSequence(seed, spawn_key=(BLOCK_STREAM, index))``.

    Raises
    ------
    InputError
        On a seed or index that is not an integer in ``0..LIMITS.max_seed``.
    """
    sequence = np.random.SeedSequence(
        as_seed(seed, "seed"), spawn_key=(BLOCK_STREAM, as_seed(index, "block index"))
    )
    return int(sequence.generate_state(1, np.uint64)[0] >> np.uint64(1))


def _blocked(protocol: str, kwargs: dict[str, object]) -> bool:
    n = kwargs.get("n")
    return protocol in DEFAULT_MIXES and isinstance(n, int) and n > BLOCK_FRAMES


def generate_blocks(
    protocol: str, seed: int = 0, *, opponents: float | None = None, **kwargs: object
) -> Iterator[FrameSet]:
    """The frames of :func:`generate`, a block at a time.

    A test set of ``n`` > :data:`BLOCK_FRAMES` frames comes in blocks of :data:`BLOCK_FRAMES`
    (the last one shorter), block ``k`` the protocol's set of seed :func:`block_seed` ``(seed,
    k)``; its ``meta`` is the set's (``seed`` the set's, ``block_frames`` the block size) with
    the block's index in ``block`` and the block's own frames' ``categories``. Any other set
    is one block, :func:`generate`'s.

    Parameters are those of :func:`generate`; ``n`` is at most ``LIMITS.max_frames``.

    Raises
    ------
    InputError
        As :func:`generate`, before the first block is drawn.
    """
    if not _blocked(protocol, kwargs):
        yield generate(protocol, seed, opponents=opponents, **kwargs)
        return
    n = as_count(kwargs["n"], "the number of frames n", minimum=1, limit="max_frames")
    seed = as_seed(seed, "seed")
    # Every argument is checked once, on a set of one frame, before the first block is drawn.
    generate(protocol, seed, opponents=opponents, **{**kwargs, "n": 1})
    for index, start in enumerate(range(0, n, BLOCK_FRAMES)):
        size = min(BLOCK_FRAMES, n - start)
        part = generate(
            protocol, block_seed(seed, index), opponents=opponents, **{**kwargs, "n": size}
        )
        meta = {**part.meta, "seed": seed, "block_frames": BLOCK_FRAMES, "block": index}
        yield replace(part, meta=meta)


def joined_meta(metas: list[dict]) -> dict:
    """The ``meta`` of a set from its blocks' (:func:`generate_blocks`): the first block's
    without its ``block`` index, with every block's ``categories`` one after another."""
    meta = {key: value for key, value in metas[0].items() if key != "block"}
    if len(metas) > 1 and all(isinstance(m.get("categories"), list) for m in metas):
        meta["categories"] = [c for m in metas for c in m["categories"]]
    return meta
