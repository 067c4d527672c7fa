"""Every data set linescan generates, by the name the command line gives it.

The still-frame protocols of the paper are drawn scene by scene (:mod:`linescan.data.protocols`);
the ``episodes`` sequences are a robot's frames while it plays (:mod:`linescan.play.episodes`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from linescan.data.frames import FrameSet
from linescan.data.protocols import DEFAULT_MIXES, PROTOCOLS
from linescan.errors import InputError
from linescan.play.episodes import episodes

__all__ = ["DATA_SETS", "generate"]

#: Data-set names (as on the command line) and their generators.
DATA_SETS: dict[str, Callable[..., FrameSet]] = {**PROTOCOLS, "episodes": episodes}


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
        Passed to the generator (``n``, ``camera_seed``, ``mix``, ...).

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
    return DATA_SETS[protocol](seed, **kwargs)
