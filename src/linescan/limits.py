"""The bounds on what linescan accepts from a user, in one place.

Every number a user can ask for that decides memory or time (frames, seeds, file sizes, digits,
nesting, durations, episodes, the sizes of a learned model) is checked against :data:`LIMITS`
before any work is done, so that a typo or a hostile file ends in one clear
:class:`~linescan.errors.InputError` or :class:`~linescan.errors.DataFileError` naming the bound
instead of a ``MemoryError`` traceback or a run that never ends. The values and the reasons for
them are in ``docs/reliability.md`` ("Bounds"); a variant is a :func:`dataclasses.replace` away.

:func:`as_integer` is the one check of an integer against bounds (a count, a seed, a camera's
pixels), beneath :mod:`linescan.validation` and :mod:`linescan.cameras` alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.errors import InputError

__all__ = ["LIMITS", "Limits", "as_integer", "is_integer", "short_repr"]


@dataclass(frozen=True)
class Limits:
    """Largest inputs accepted.

    Attributes
    ----------
    max_frames : int
        Frames in one set, generated or read from an ``.npz`` archive. ``generate``, ``evaluate``
        and ``predict`` hold one block of frames at a time, so the bound is one of disk (what a
        set takes, measured by ``benchmarks/large_data.py``: ``docs/data.md``); a set loaded
        whole (:func:`~linescan.data.io.load_frames`) holds its 192 bytes a large-test frame
        in memory.
    max_batch_frames : int
        Frames (or other items) allocated in one batch: rendered or traced at once, drawn by
        one sampler, read whole from a CSV file (scanlines, labels, odometry), or generated in
        one piece (``episodes``). A frame being drawn and rendered takes several kB (its
        candidates' traces, the blur's sub-exposures), so this bound is one of memory.
    max_seeds : int
        Seeds in one benchmark run (each is a paper-train and a paper-test set and every fit).
    max_seed : int
        Largest seed (numpy takes any integer; 2**63 - 1 keeps seeds in an int64 of a file).
    max_file_bytes : int
        Largest CSV or JSON text file read (2,000,000 CSV lines of 64 grey levels are about
        0.5 GB).
    max_array_bytes : int
        Largest array an ``.npz`` member may claim in its header (bytes, before decompression).
    max_integer_digits : int
        Digits of one integer in a CSV field or a JSON file; no value linescan reads needs more
        than 20 (a seed), and Python's own guard would otherwise answer with a traceback.
    max_json_depth : int
        Nesting of arrays and objects in a JSON file (a model file needs 4).
    max_state_magnitude : float
        Largest absolute value of a number in a recogniser's saved state (weights, thresholds);
        larger ones overflow the forward passes to infinity.
    max_model_bytes : int
        Largest model file (a saved recogniser, JSON) read; refused from its size, before it is
        parsed. The largest model the other bounds allow, a pixel network of
        ``max_model_parameters`` weights, is about 7.6 MB as :meth:`Recogniser.save
        <linescan.perception.base.Recogniser.save>` writes it (the shipped ones: 11,236 weights,
        0.28 MB).
    max_model_parameters : int
        Weights and biases of one pixel network (23 times the shipped model's 11,236).
    max_units : int
        Channels of a pixel network's layers, hidden units of the paper's network, rules of the
        neuro-fuzzy system (the shipped network has 24 channels), units of a learned policy's
        layers (the shipped policy: 64).
    max_taps : int
        Width of a pixel network's layer (``window``, ``kernel``; the shipped ones: 5 and 3).
    max_layers : int
        Dilated layers of a pixel network (entries of ``dilations``; the shipped ones: 6), layers
        of a learned policy (the shipped one: 3).
    max_dilation : int
        Dilation of a pixel network's layer (the shipped ones reach 32 on the K213's 64 pixels;
        256 spans a camera of 512).
    max_batch_size : int
        Frames of one training step of a pixel network (the shipped model: 32); its gradient
        keeps every layer's inputs for the batch.
    max_copies : int
        Augmented copies of each training frame per epoch.
    max_epochs : int
        Passes or steps of a fit (the paper's network: 100,000 epochs).
    max_duration : float
        Seconds of one match, played (``play``, ``match``, ``serve-serial``) or driven and
        recorded on a robot (``drive``, ``record``): an hour.
    max_control_steps : int
        Control steps of one drive (``drive --steps``): an hour of 50 ms steps.
    max_episodes : int
        Episodes of one study (``match --episodes``, ``benchmark --search``,
        ``--search-trials``).
    max_video_pictures : int
        Pictures of one match view (GIF or MP4), all of which are held until it is written:
        ten minutes of play at the view's 5 pictures a second, about 0.9 GB.
    max_env_steps : int
        Environment steps of one training run (``learn --steps``): about 14 hours at 2,000
        steps a second.
    max_envs : int
        Sub-environments of one batched environment (``KheperaSotVectorEnv``, ``learn --envs``):
        each is a match of the simulator, held in memory (about 0.1 MB).
    max_processes : int
        Worker processes of one training run (``learn --processes``).
    """

    max_frames: int = 10_000_000
    max_batch_frames: int = 2_000_000
    max_seeds: int = 1_000
    max_seed: int = 2**63 - 1
    max_file_bytes: int = 1 << 30
    max_array_bytes: int = 1 << 30
    max_integer_digits: int = 20
    max_json_depth: int = 32
    max_state_magnitude: float = 1e6
    max_model_bytes: int = 16 << 20
    max_model_parameters: int = 262_144
    max_units: int = 128
    max_taps: int = 15
    max_layers: int = 12
    max_dilation: int = 256
    max_batch_size: int = 256
    max_copies: int = 64
    max_epochs: int = 1_000_000
    max_duration: float = 3600.0
    max_control_steps: int = 72_000
    max_episodes: int = 10_000
    max_video_pictures: int = 3_000
    max_env_steps: int = 100_000_000
    max_envs: int = 4_096
    max_processes: int = 64


#: The limits every check uses.
LIMITS = Limits()


def short_repr(value: object) -> str:
    """``repr(value)``, cut short for a message: a hostile integer may have thousands of digits."""
    text = repr(value) if not isinstance(value, int) or abs(value) < 10**30 else "a huge integer"
    return text if len(text) <= 40 else text[:37] + "..."


def is_integer(value: object) -> bool:
    """Whether ``value`` is an integer as a count or a seed must be: an int or a numpy integer,
    never a bool."""
    return not isinstance(value, bool) and isinstance(value, int | np.integer)


def as_integer(value: object, name: str, low: int, high: int) -> int:
    """An integer argument in ``low..high`` (an int or a numpy integer, not a bool), as an int.

    Parameters
    ----------
    value : object
        What was given.
    name : str
        What to call it in the message.
    low, high : int
        The least and the largest value allowed.

    Raises
    ------
    InputError
        ``"{name} must be an integer in {low}..{high}; got {value}"``.
    """
    if not is_integer(value) or not low <= value <= high:
        raise InputError(f"{name} must be an integer in {low}..{high}; got {short_repr(value)}")
    return int(value)
