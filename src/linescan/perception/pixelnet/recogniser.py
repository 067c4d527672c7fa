"""The pixel network as a recogniser: hyper-parameters, its model file, fit and predict.

:class:`PixelNetRecogniser` follows the estimator contract of
:class:`~linescan.perception.base.Recogniser`. ``fit`` is minibatch Adam
(:class:`~linescan.perception.optim.Adam`) on the pixels' cross-entropy
(:func:`~linescan.perception.pixelnet.network.network_gradients`), each batch varied by the
augmentation its ``augment`` keyword names
(:data:`~linescan.perception.pixelnet.augmentation.AUGMENTATIONS`). Prediction runs the forward
pass on chunks of :data:`SCORE_CHUNK` frames (so that each layer's matrices stay in cache), then
the arg-max and the one-ball clean-up in one loop kernel
(:func:`~linescan.perception.pixelnet.cleanup.one_ball_kernel`). The learned state a model file
may hold is declared in :attr:`PixelNetRecogniser.state_fields`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import numpy as np
from threadpoolctl import threadpool_limits

from linescan.cameras import LineCameraSpec
from linescan.errors import InputError, NotFittedError
from linescan.jit import kernel, resolve_backend
from linescan.labels import Label
from linescan.limits import LIMITS
from linescan.perception.base import CAMERA_RESAMPLE, Recogniser, StateField, check_number
from linescan.perception.distance import attach_ball_distance
from linescan.perception.optim import Adam
from linescan.perception.pixelnet.augmentation import AUGMENTATIONS, epoch_batches
from linescan.perception.pixelnet.cleanup import one_ball_kernel
from linescan.perception.pixelnet.network import (
    N_CLASSES,
    Layer,
    initial_parameters,
    layer_shapes,
    log_softmax,
    n_parameters,
    network_forward,
    network_gradients,
    network_inputs,
)
from linescan.progress import Progress
from linescan.representations.percept import Percept
from linescan.validation import as_array, as_count, as_scanlines, as_seed

__all__ = [
    "FINAL_RATE_FRACTION",
    "LABEL_SET",
    "MAX_MODEL_PIXELS",
    "MAX_WEIGHT",
    "SCORE_CHUNK",
    "PixelNetRecogniser",
]

#: The classes the network scores, in label-code order; saved with a model so that a model for
#: another label set is refused.
LABEL_SET = ",".join(label.name for label in Label)
#: Bound on every learned weight accepted from a file (trained weights stay far below it).
MAX_WEIGHT = 1e3

#: Most pixels a model file may say its model was trained for (a sanity bound on the file).
MAX_MODEL_PIXELS = 65_536
#: The learning rate falls linearly from ``learning_rate`` to this fraction of it by the last step.
FINAL_RATE_FRACTION = 0.1
#: Frames per numpy pass in prediction: each layer's im2col matrix of 64 frames (4,096 rows of up
#: to 72 floats) stays in the core's cache, where one pass over a large batch spends its time
#: moving memory (measured in docs/pixelnet.md: 64 frames a pass ran 2 to 4 times as fast as one
#: pass over 100,000).
SCORE_CHUNK = 64


class PixelNetRecogniser(Recogniser):
    """Per-pixel labels from a small dilated 1-D convolutional network.

    Parameters
    ----------
    window : int
        Width of the first layer (odd).
    kernel : int
        Width of the hidden layers (odd; 1 makes a window MLP).
    dilations : sequence of int
        Dilation of each hidden layer.
    channels : int
        Channels of every hidden layer.
    separable : bool
        Each dilated layer depthwise-separable: a ``kernel``-wide convolution of each channel
        alone, then a 1 × 1 layer mixing the channels (``kernel + channels`` multiply-adds a
        channel instead of ``kernel · channels``).
    n_epochs : int
        Passes over the (augmented) training frames.
    batch_size : int
        Frames per Adam step.
    learning_rate : float
        Adam's step size at the start; it decays linearly to :data:`FINAL_RATE_FRACTION` of it
        by the last step.
    copies : int
        Augmented copies of each training frame per epoch (a small training set is seen
        ``copies`` times each epoch, each time varied anew).
    ball_weight : float
        Weight of a BALL pixel in the loss (the other classes weigh 1). Below 1 a ball is dearer
        to report: fewer false balls on views without one, more balls missed.
    augment : {"splice", "camera", "mirror"}
        How each batch is varied (:data:`~linescan.perception.pixelnet.AUGMENTATIONS`):
        cut-and-paste between the frames and the camera model's variations
        (:data:`~linescan.perception.pixelnet.SPLICE_AUGMENT`), the camera model's variations
        with a zoom (:data:`~linescan.perception.pixelnet.AUGMENT`), or mirroring alone.
    seed : int
        Seeds the initial weights, the batch order and the augmentation.
    backend : {"auto", "numba", "python"}
        Whether the one-ball kernel of prediction runs compiled or interpreted
        (:data:`~linescan.jit.BACKENDS`); the network itself is numpy either way.
    mirror_average : bool
        Score every frame twice, as seen and mirrored left to right (the field is symmetric), and
        add the two passes' log-probabilities pixel by pixel: twice the multiply-adds, in the
        same numpy passes (a single frame goes through as a batch of two).
    turn_input : bool
        The network also takes the robot's rate of turn during the exposure (the encoders give
        it), which sets the motion blur (:func:`~linescan.perception.pixelnet.network_inputs`).
        Such a model is fitted with each frame's turn rate (``fit_frames(..., turn_rate=)``,
        ``linescan train --turn-input``; the camera and splice augmentations make blur of their
        own, so it takes ``augment="mirror"``), and reads frames through
        :meth:`predict_turning`; plain :meth:`predict` takes the robot to stand still.

    Attributes
    ----------
    parameters_ : numpy.ndarray of float32, shape (n_parameters,)
        Every weight and bias (see :func:`~linescan.perception.pixelnet.network_forward`).
    n_pixels_ : int
        Pixels per frame the network was trained on.
    label_set_ : str
        The class names it scores, comma-separated (:data:`LABEL_SET`).
    training_loss_ : float
        Mean cross-entropy of the last epoch's batches.
    """

    name: ClassVar[str] = "pixelnet"
    learns: ClassVar[bool] = True
    #: Trained at one camera's angular pitch, it reads another's frames resampled onto it.
    camera_rule: ClassVar[str] = CAMERA_RESAMPLE

    def __init__(
        self,
        *,
        window: int = 5,
        kernel: int = 3,
        dilations: Sequence[int] = (1, 2, 4, 8),
        channels: int = 12,
        separable: bool = False,
        n_epochs: int = 400,
        batch_size: int = 32,
        learning_rate: float = 0.01,
        copies: int = 2,
        ball_weight: float = 1.0,
        augment: str = "splice",
        seed: int = 0,
        backend: str = "auto",
        mirror_average: bool = False,
        turn_input: bool = False,
    ) -> None:
        self.window = window
        self.kernel = kernel
        # A JSON file gives a list: kept as a tuple so that a loaded model equals the saved one.
        self.dilations = tuple(dilations) if isinstance(dilations, list) else dilations
        self.channels = channels
        self.separable = separable
        self.n_epochs = n_epochs
        self.batch_size = batch_size
        self.learning_rate = learning_rate
        self.copies = copies
        self.ball_weight = ball_weight
        self.augment = augment
        self.seed = seed
        self.backend = backend
        self.mirror_average = mirror_average
        self.turn_input = turn_input
        self.check_params()

    # -- hyper-parameters -------------------------------------------------------------------
    def check_params(self) -> None:
        """Widths odd and ≥ 1, counts ≥ 1, dilations ≥ 1, rates and weights > 0; every size
        that decides memory or time within :data:`~linescan.limits.LIMITS` (widths, layers,
        dilations, channels, batch, copies, epochs, and the weights they make)."""
        for name in ("window", "kernel"):
            width = as_count(
                getattr(self, name), f"{self.name}: {name}", minimum=1, maximum=LIMITS.max_taps
            )
            if width % 2 == 0:
                raise InputError(f"{self.name}: {name} must be odd (centred taps); got {width}")
        if isinstance(self.dilations, (str, bytes)) or not isinstance(self.dilations, Sequence):
            raise InputError(
                f"{self.name}: dilations must be a sequence of ints; got {self.dilations!r}"
            )
        as_count(
            len(self.dilations), f"{self.name}: the count of dilations", maximum=LIMITS.max_layers
        )
        for d in self.dilations:
            as_count(d, f"{self.name}: dilation", minimum=1, maximum=LIMITS.max_dilation)
        for name in ("separable", "mirror_average", "turn_input"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(
                    f"{self.name}: {name} must be true or false; got {getattr(self, name)!r}"
                )
        sizes = {
            "channels": LIMITS.max_units,
            "n_epochs": LIMITS.max_epochs,
            "batch_size": LIMITS.max_batch_size,
            "copies": LIMITS.max_copies,
        }
        for name, most in sizes.items():
            as_count(getattr(self, name), f"{self.name}: {name}", minimum=1, maximum=most)
        check_number(self.name, "learning_rate", self.learning_rate, minimum=0.0, strict=True)
        check_number(self.name, "ball_weight", self.ball_weight, minimum=0.0, strict=True)
        if self.augment not in AUGMENTATIONS:
            raise InputError(
                f"{self.name}: augment must be one of {sorted(AUGMENTATIONS)}; got {self.augment!r}"
            )
        if self.turn_input and self.augment != "mirror":
            raise InputError(
                f"{self.name}: turn_input takes augment='mirror' (the {self.augment!r}"
                " augmentation blurs frames without a turn rate to match); got"
                f" {self.augment!r}"
            )
        as_seed(self.seed, f"{self.name}: seed")
        resolve_backend(self.backend)
        as_count(
            n_parameters(self.layers),
            f"{self.name}: the network's weights and biases",
            maximum=LIMITS.max_model_parameters,
        )

    @property
    def layers(self) -> list[Layer]:
        """The network's layers (:func:`~linescan.perception.pixelnet.layer_shapes`)."""
        return layer_shapes(
            int(self.window),
            int(self.kernel),
            self.dilations,
            int(self.channels),
            self.separable,
            extra_inputs=int(bool(self.turn_input)),
        )

    #: The learned state a model file may hold: the flat weight vector (its length set by the
    #: architecture), the pixel count and label set it was trained for, and the last loss.
    state_fields: ClassVar[dict[str, StateField]] = {
        "parameters_": StateField(shape=("n_parameters",), low=-MAX_WEIGHT, high=MAX_WEIGHT),
        "n_pixels_": StateField(kind="int", low=1, high=MAX_MODEL_PIXELS),
        "label_set_": StateField(kind="str"),
        "training_loss_": StateField(low=0.0),
    }

    def state_sizes(self) -> dict[str, int]:
        """The weight vector's length for this architecture."""
        return {"n_parameters": n_parameters(self.layers)}

    def check_state(self) -> None:
        """Declared keys and fields (the base class: shape, finite, within ±:data:`MAX_WEIGHT`);
        pixel count and label set those of this library; weights floats, kept as float32."""
        super().check_state()
        if self.n_pixels_ != self.camera.n_pixels or isinstance(self.n_pixels_, bool):
            raise InputError(
                f"{self.name}: the model was trained for {self.n_pixels_!r} pixels, not the"
                f" {self.camera.n_pixels} of its camera {self.camera.describe()}"
            )
        if self.label_set_ != LABEL_SET:
            raise InputError(
                f"{self.name}: the model scores labels {self.label_set_!r}, not {LABEL_SET!r}"
            )
        flat = self.parameters_
        shape = (n_parameters(self.layers),)
        if not isinstance(flat, np.ndarray) or flat.shape != shape:
            got = getattr(flat, "shape", type(flat).__name__)
            raise InputError(f"{self.name}: parameters_ must have shape {shape}; got {got}")
        # Finite and within ±MAX_WEIGHT: the field's bounds, checked by super() first.
        if not np.issubdtype(flat.dtype, np.floating):
            raise InputError(f"{self.name}: parameters_ must hold finite floats")
        self.parameters_ = flat.astype(np.float32)
        self.training_loss_ = check_number(self.name, "training_loss_", self.training_loss_)

    # -- learning ---------------------------------------------------------------------------
    def _turn_rates(self, turn_rate: object, n: int) -> np.ndarray | None:
        """A turn_input model's per-frame turn rates (shape (n,), finite); None without one."""
        if not self.turn_input:
            if turn_rate is not None:
                raise InputError(f"{self.name}: turn_rate given to a model without turn_input")
            return None
        if turn_rate is None:
            raise InputError(f"{self.name}: a turn_input model needs each frame's turn_rate")
        rates = as_array(turn_rate, "turn_rate", dtype=np.float64)
        if rates.shape != (n,):
            raise InputError(f"turn_rate must have shape ({n},) for {n} frames; got {rates.shape}")
        if not np.all(np.isfinite(rates)):
            bad = int(np.flatnonzero(~np.isfinite(rates))[0])
            raise InputError(f"turn_rate is NaN or infinite (first in frame {bad})")
        return rates

    @staticmethod
    def _inputs(x: np.ndarray, turn: np.ndarray | None, rows: np.ndarray | slice) -> np.ndarray:
        """Network inputs of frames ``x``, which are rows ``rows`` of the turn rates ``turn``."""
        return network_inputs(x, None if turn is None else turn[rows])

    def _fit(self, scanlines: np.ndarray, labels: np.ndarray) -> None:
        # A step multiplies matrices of a few thousand rows: a second BLAS thread only waits on
        # the first (a fit ran 8 times slower with two on the shared 2-core machine).
        if self.turn_input:
            raise InputError(
                f"{self.name}: a turn_input model needs each frame's turn rate to fit; use"
                " fit_frames(scanlines, labels, turn_rate=...) or linescan train --turn-input"
            )
        with threadpool_limits(limits=1, user_api="blas"):
            self.fit_frames(scanlines, labels, quiet=True)

    def fit_frames(
        self,
        scanlines: np.ndarray,
        labels: np.ndarray,
        quiet: bool = True,
        turn_rate: np.ndarray | None = None,
    ) -> PixelNetRecogniser:
        """Fit on validated frames, with a progress bar unless ``quiet``.

        Parameters
        ----------
        scanlines : numpy.ndarray of float, shape (N, 64)
            Grey levels on [0, 1].
        labels : numpy.ndarray of int, shape (N, 64)
        quiet : bool
        turn_rate : numpy.ndarray of float, shape (N,), optional
            Each frame's rate of turn during its exposure, rad/s: needed with ``turn_input``,
            refused without it.

        Returns
        -------
        PixelNetRecogniser
            ``self``.
        """
        self.check_params()
        n = scanlines.shape[0]
        if n == 0:
            raise InputError(f"{self.name}: fit needs at least one frame")
        turn = self._turn_rates(turn_rate, n)
        rng = np.random.default_rng(int(self.seed))
        layers = self.layers
        flat = initial_parameters(layers, rng)
        class_weight = np.ones(N_CLASSES)
        class_weight[Label.BALL] = float(self.ball_weight)
        per_epoch = n * int(self.copies)
        batch = int(self.batch_size)
        steps_per_epoch = max(1, -(-per_epoch // batch))
        total_steps = steps_per_epoch * int(self.n_epochs)
        optimiser = Adam([flat], float(self.learning_rate))
        spec = AUGMENTATIONS[self.augment]
        x = np.asarray(scanlines, dtype=np.float32)
        y = np.asarray(labels, dtype=np.int8)
        losses: list[float] = []
        with Progress(quiet=quiet) as bar:
            task = bar.add_task(f"{self.name}: fit", total_steps)
            for _ in range(int(self.n_epochs)):
                order = rng.permutation(per_epoch) % n
                losses = []
                for features, yb in epoch_batches(
                    x, y, order, batch, rng, spec, lambda xb, rows: self._inputs(xb, turn, rows)
                ):
                    loss, grad = network_gradients(features, yb, flat, layers, class_weight)
                    # Linear decay: large steps early, a settled end.
                    done = optimiser.steps / total_steps
                    rate = float(self.learning_rate) * (1.0 - (1.0 - FINAL_RATE_FRACTION) * done)
                    optimiser.step([grad], rate)
                    losses.append(loss)
                    bar.advance(task)
        self.parameters_ = flat
        self.n_pixels_ = int(scanlines.shape[1])
        self.label_set_ = LABEL_SET
        self.training_loss_ = float(np.mean(losses))
        return self

    # -- prediction -------------------------------------------------------------------------
    def scores(self, scanlines: np.ndarray, turn_rate: np.ndarray | None = None) -> np.ndarray:
        """Class scores of every pixel, shape (N, 64, 4), of validated float scanlines.

        The frames go through :func:`~linescan.perception.pixelnet.network_forward`
        :data:`SCORE_CHUNK` at a time; with ``mirror_average``, half as many frames a pass, each
        beside its mirror image, and the scores are the sum of the two passes' log-probabilities.
        A ``turn_input`` model reads ``turn_rate`` (shape (N,), rad/s; standing still when None).
        """
        if scanlines.shape[1] != self.n_pixels_:
            raise InputError(
                f"{self.name}: the model takes {self.n_pixels_} pixels; got {scanlines.shape[1]}"
            )
        turn = None
        if self.turn_input:
            turn = np.zeros(scanlines.shape[0]) if turn_rate is None else turn_rate
        scores = np.empty((*scanlines.shape, N_CLASSES), dtype=np.float32)
        layers = self.layers
        mirrored = bool(self.mirror_average)
        step = SCORE_CHUNK // 2 if mirrored else SCORE_CHUNK
        for start in range(0, scanlines.shape[0], step):
            part = scanlines[start : start + step]
            rows = slice(start, start + step)
            if not mirrored:
                scores[rows], _ = network_forward(
                    self._inputs(part, turn, rows), self.parameters_, layers
                )
                continue
            m = part.shape[0]
            both_turn = None if turn is None else np.concatenate([turn[rows], turn[rows]])
            both, _ = network_forward(
                network_inputs(np.concatenate([part, part[:, ::-1]]), both_turn),
                self.parameters_,
                layers,
            )
            scores[rows] = log_softmax(both[:m]) + log_softmax(both[m:, ::-1])
        return scores

    def predict_turning(
        self, scanlines: object, turn_rate: object, camera: object = None
    ) -> Percept:
        """:meth:`predict` of frames taken while the robot turns.

        Parameters
        ----------
        scanlines : array_like, shape (N, n_pixels)
        turn_rate : array_like of float, shape (N,)
            Each frame's rate of turn during its exposure, rad/s (the encoders' Δθ over the
            control period); only a ``turn_input`` model reads it, the others ignore it.
        camera : LineCameraSpec or str, optional
            The camera that took them (default the fitted one); another camera's frames are
            resampled as :meth:`predict` does, each window with its frame's turn rate.

        Returns
        -------
        Percept
        """

        def label(frames: np.ndarray, rows: np.ndarray, seen_by: LineCameraSpec) -> Percept:
            turn = None
            if self.turn_input and turn_rate is not None:
                # Every scanline has its rows, in order: the last row counts them.
                n_frames = int(rows[-1]) + 1 if rows.size else 0
                turn = self._turn_rates(turn_rate, n_frames)[rows]
            return self._percept_of(self.scores(frames, turn), seen_by)

        return self._recognise(scanlines, camera, label)

    def predict_with_ball_probability(
        self, scanlines: object, turn_rate: object = None
    ) -> tuple[Percept, np.ndarray]:
        """:meth:`predict` (of the fitted camera) and each pixel's probability of being ball,
        from one forward pass: the optional evidence hook of
        :class:`~linescan.modeling.tracking.TrackingRecogniser`. A ``turn_input`` model reads
        ``turn_rate`` (shape (N,), rad/s; standing still when None); the others ignore it.

        Returns
        -------
        tuple of Percept and numpy.ndarray of float, shape (N, 64)
            The percept and the softmax of :meth:`scores` in the ball's column.
        """
        if not self.is_fitted():
            raise NotFittedError(f"{self.name} must be fitted before predict")
        self.check_params()
        x = as_scanlines(scanlines, camera=self.camera)
        turn = None
        if self.turn_input and turn_rate is not None:
            turn = self._turn_rates(turn_rate, x.shape[0])
        scores = self.scores(x, turn)
        percept = attach_ball_distance(
            self._percept_of(scores, self.camera), self.ball_distance.for_camera(self.camera)
        )
        wide = scores.astype(np.float64)
        # p_ball = 1 / sum_c exp(score_c - score_ball), without overflow for a confident pixel.
        return percept, 1.0 / np.exp(wide - wide[..., Label.BALL : Label.BALL + 1]).sum(axis=-1)

    def _predict(self, scanlines: np.ndarray, camera: LineCameraSpec | None = None) -> Percept:
        return self._percept_of(self.scores(scanlines), camera)

    def _percept_of(self, scores: np.ndarray, camera: LineCameraSpec | None) -> Percept:
        labels = np.empty(scores.shape[:2], dtype=np.int8)
        kernel(one_ball_kernel, self.backend)(scores, labels)
        return Percept.from_labels(labels, camera=camera or self.camera)
