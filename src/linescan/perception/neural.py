"""The paper's neural network (section IV.2, Table 1): ball presence and position from a scanline.

A 65-4-2 multilayer perceptron trained by back-propagation with momentum. Its two outputs are

- output 1, *presence*: 1 when the ball is in view, 0 when not (decided at ``presence_threshold``);
- output 2, *position*: the ball's centre pixel ``(first + last) / 2`` divided by the last
  pixel's index (63 on the K213), so 0 is the left end of the image and 1 the right; its
  error is back-propagated only on frames with a ball (on the others the target does not exist,
  and the output is ignored at prediction).

The paper's *near / medium / far* are the cells its training set is drawn from (``paper-train``
puts 10 frames in each distance × third cell); with two outputs, both spent on presence and
position, the network gives no distance class (Table 2 scores it on presence and location only).

Training is full batch: one update per epoch, ``v ← momentum · v − learning_rate · ḡ``,
``w ← w + v``, with ``ḡ`` the gradient of the squared error *averaged* over the patterns (why
full batch, and why the mean rather than the sum, with the measurements behind both:
``docs/paper.md``, "Measurements behind the defaults"). Several seeds train at once as one
wider network with a block-diagonal output layer (:meth:`NeuralRecogniser.fit_many`).

The network has one input per pixel, so it reads only the frames of the camera it was fitted
on: fitted on another camera's frames it has that camera's pixels and a bias as inputs (129 on
a 128-pixel camera), and a model file records which.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from scipy.special import expit

from linescan.cameras import LineCameraSpec, as_camera
from linescan.errors import InputError, NotFittedError
from linescan.labels import Label, label_runs_extent
from linescan.limits import LIMITS
from linescan.paper import TABLE_1
from linescan.perception.base import CAMERA_FITTED, Recogniser, StateField, check_number
from linescan.representations.percept import Percept
from linescan.validation import as_count, as_labels, as_scanlines, as_seed

__all__ = ["ACTIVATIONS", "NeuralRecogniser", "ball_targets", "train_backprop"]

#: Hidden-unit activations; the outputs are always logistic (their targets lie on [0, 1]).
ACTIVATIONS = ("logistic", "tanh")

#: Number of network outputs: presence and position.
N_OUTPUTS = TABLE_1.n_outputs
_PRESENCE, _POSITION = 0, 1


def ball_targets(labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Training targets of the network from per-pixel labels.

    Parameters
    ----------
    labels : numpy.ndarray of int, shape (N, n_pixels)
        Per-pixel label codes.

    Returns
    -------
    targets : numpy.ndarray of float64, shape (N, 2)
        Column 0: 1.0 where any pixel is BALL, else 0.0. Column 1: the centre
        ``(first + last) / 2`` of the BALL pixels divided by ``n_pixels - 1`` (63 on the
        K213); 0.0 where there is no ball.
    error_mask : numpy.ndarray of float64, shape (N, 2)
        1.0 where an output's error is trained, 0.0 where not (position on frames without a ball).
    """
    extent = label_runs_extent(labels, Label.BALL, mode="span")
    seen = extent[:, 0] >= 0
    targets = np.zeros((labels.shape[0], N_OUTPUTS))
    targets[:, _PRESENCE] = seen
    last_pixel = labels.shape[1] - 1
    targets[seen, _POSITION] = extent[seen].sum(axis=1) / (2.0 * last_pixel)
    error_mask = np.ones_like(targets)
    error_mask[:, _POSITION] = seen
    return targets, error_mask


def _with_bias(x: np.ndarray) -> np.ndarray:
    """Append the bias input: shape (N, P) -> (N, P + 1), last column 1."""
    return np.concatenate([x, np.ones((x.shape[0], 1))], axis=1)


def _logistic_inplace(pre: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Logistic sigmoid ``1 / (1 + exp(-pre))`` written into ``out`` (``pre`` is overwritten).

    Four SIMD ufuncs are about three times faster than :func:`scipy.special.expit` on the
    training loop's arrays; ``exp`` overflowing to infinity gives the right limit, 0 (call it
    under ``np.errstate(over="ignore")``).
    """
    np.negative(pre, out=pre)
    np.exp(pre, out=pre)
    pre += 1.0
    return np.reciprocal(pre, out=out)


def _hidden_activation(pre: np.ndarray, activation: str) -> np.ndarray:
    if activation == "logistic":
        return expit(pre)
    return np.tanh(pre)


def train_backprop(
    inputs: np.ndarray,
    targets: np.ndarray,
    error_mask: np.ndarray,
    hidden_weights: np.ndarray,
    output_weights: np.ndarray,
    *,
    learning_rate: float,
    momentum: float,
    n_epochs: int,
    activation: str = "logistic",
) -> tuple[np.ndarray, np.ndarray]:
    """Full-batch back-propagation with momentum for S networks at once.

    Minimises ``E = 1/(2N) Σ_patterns Σ_outputs mask · (output − target)²`` (the mean over the
    N patterns) for each network by ``v ← momentum · v − learning_rate · ∂E/∂w``, ``w ← w + v``,
    once per epoch; pass ``learning_rate · N`` for the summed gradient. The S networks
    share the inputs and are laid side by side: hidden layer (65, S·H), output layer a
    block-diagonal (S·H + 1, S·2) whose off-block weights stay exactly zero.

    Parameters
    ----------
    inputs : numpy.ndarray of float64, shape (N, D)
        Inputs including the bias column (D = 65 here).
    targets, error_mask : numpy.ndarray of float64, shape (N, O)
        Output targets and which of them are trained (1.0) or ignored (0.0).
    hidden_weights : numpy.ndarray of float64, shape (S, D, H)
        Initial input-to-hidden weights of each network.
    output_weights : numpy.ndarray of float64, shape (S, H + 1, O)
        Initial hidden-to-output weights; the last row is the bias.
    learning_rate, momentum : float
        Step size and momentum coefficient.
    n_epochs : int
        Number of full-batch updates.
    activation : {"logistic", "tanh"}
        Hidden-unit activation.

    Returns
    -------
    hidden_weights : numpy.ndarray of float64, shape (S, D, H)
    output_weights : numpy.ndarray of float64, shape (S, H + 1, O)
        The trained weights.
    """
    wide = _WideNetworks.pack(hidden_weights, output_weights)
    _run_epochs(
        wide,
        inputs,
        np.tile(targets, wide.n_nets),
        # The learning rate and the 1/N of the mean gradient are folded into the output error,
        # so the gradients come out scaled.
        np.tile(error_mask, wide.n_nets) * (learning_rate / targets.shape[0]),
        momentum=momentum,
        n_epochs=n_epochs,
        logistic=activation == "logistic",
    )
    return wide.unpack()


@dataclass(eq=False)
class _WideNetworks:
    """S networks side by side: hidden layer (D, S·H), output layer (S·H + 1, S·O) block-diagonal.

    All weights live in one flat buffer (and the gradients and velocities in two more), so that
    the momentum step is three array operations whatever the number of layers and networks;
    ``block`` is 1 on the output weights that belong to a network and 0 off its block.
    """

    n_nets: int
    n_hidden: int
    n_out: int
    params: np.ndarray
    grads: np.ndarray
    velocity: np.ndarray
    w_hidden: np.ndarray  # (D, S·H) view of params, network-major columns
    w_out: np.ndarray  # (S·H + 1, S·O) view of params
    g_hidden: np.ndarray  # views of grads, the same shapes
    g_out: np.ndarray
    block: np.ndarray

    @classmethod
    def pack(cls, hidden_weights: np.ndarray, output_weights: np.ndarray) -> _WideNetworks:
        """Lay (S, D, H) and (S, H + 1, O) weights side by side."""
        n_nets, n_in, n_hidden = hidden_weights.shape
        n_out = output_weights.shape[2]
        wide_hidden, wide_out = n_nets * n_hidden, n_nets * n_out
        n_first = n_in * wide_hidden
        params = np.zeros(n_first + (wide_hidden + 1) * wide_out)
        grads = np.zeros_like(params)
        w_hidden = params[:n_first].reshape(n_in, wide_hidden)
        w_out = params[n_first:].reshape(wide_hidden + 1, wide_out)
        w_hidden[...] = hidden_weights.transpose(1, 0, 2).reshape(n_in, wide_hidden)
        block = np.zeros((wide_hidden + 1, wide_out))
        for net in range(n_nets):
            rows = slice(net * n_hidden, (net + 1) * n_hidden)
            cols = slice(net * n_out, (net + 1) * n_out)
            w_out[rows, cols] = output_weights[net, :n_hidden]
            w_out[wide_hidden, cols] = output_weights[net, n_hidden]
            block[rows, cols] = 1.0
        block[wide_hidden] = 1.0
        return cls(
            n_nets=n_nets,
            n_hidden=n_hidden,
            n_out=n_out,
            params=params,
            grads=grads,
            velocity=np.zeros_like(params),
            w_hidden=w_hidden,
            w_out=w_out,
            g_hidden=grads[:n_first].reshape(n_in, wide_hidden),
            g_out=grads[n_first:].reshape(wide_hidden + 1, wide_out),
            block=block,
        )

    def unpack(self) -> tuple[np.ndarray, np.ndarray]:
        """The weights of each network again: (S, D, H) and (S, H + 1, O)."""
        n_nets, n_hidden, n_out = self.n_nets, self.n_hidden, self.n_out
        wide_hidden = n_nets * n_hidden
        n_in = self.w_hidden.shape[0]
        hidden = self.w_hidden.reshape(n_in, n_nets, n_hidden).transpose(1, 0, 2).copy()
        out = np.empty((n_nets, n_hidden + 1, n_out))
        for net in range(n_nets):
            cols = slice(net * n_out, (net + 1) * n_out)
            out[net, :n_hidden] = self.w_out[net * n_hidden : (net + 1) * n_hidden, cols]
            out[net, n_hidden] = self.w_out[wide_hidden, cols]
        return hidden, out


def _run_epochs(
    wide: _WideNetworks,
    inputs: np.ndarray,
    wide_targets: np.ndarray,
    scaled_mask: np.ndarray,
    *,
    momentum: float,
    n_epochs: int,
    logistic: bool,
) -> None:
    """Forward, backward and momentum step, ``n_epochs`` times, in place on ``wide``."""
    n_patterns = inputs.shape[0]
    wide_hidden, wide_out = wide.w_hidden.shape[1], wide.w_out.shape[1]
    inputs_t = np.ascontiguousarray(inputs.T)  # (D, N)
    w_hidden, w_out, g_hidden, g_out = wide.w_hidden, wide.w_out, wide.g_hidden, wide.g_out
    w_out_hidden_rows = w_out[:wide_hidden]
    # Preallocated buffers: an epoch allocates nothing.
    hidden_pre = np.empty((n_patterns, wide_hidden))
    hidden_ext = np.ones((n_patterns, wide_hidden + 1))  # last column: bias input of layer 2
    hidden = hidden_ext[:, :wide_hidden]
    hidden_slope = np.empty((n_patterns, wide_hidden))
    output = np.empty((n_patterns, wide_out))
    output_slope = np.empty((n_patterns, wide_out))
    delta_out = np.empty((n_patterns, wide_out))
    delta_hidden = np.empty((n_patterns, wide_hidden))
    hidden_ext_t = hidden_ext.T

    with np.errstate(over="ignore"):  # exp(-x) -> inf for very negative x is harmless
        for _ in range(n_epochs):
            # forward: (N, D) @ (D, S·H) -> (N, S·H); (N, S·H + 1) @ (S·H + 1, S·O) -> (N, S·O)
            np.dot(inputs, w_hidden, out=hidden_pre)
            if logistic:
                _logistic_inplace(hidden_pre, out=hidden)
            else:
                np.tanh(hidden_pre, out=hidden)
            np.dot(hidden_ext, w_out, out=output)
            _logistic_inplace(output, out=output)
            # output error times the logistic slope o (1 - o), masked and scaled: (N, S·O)
            np.subtract(output, wide_targets, out=delta_out)
            delta_out *= scaled_mask
            delta_out *= output
            np.subtract(1.0, output, out=output_slope)
            delta_out *= output_slope
            # backward: gradients of both layers and the hidden error (N, S·H)
            np.dot(hidden_ext_t, delta_out, out=g_out)
            g_out *= wide.block
            np.dot(delta_out, w_out_hidden_rows.T, out=delta_hidden)
            if logistic:
                np.subtract(1.0, hidden, out=hidden_slope)
                hidden_slope *= hidden
            else:
                np.multiply(hidden, hidden, out=hidden_slope)
                np.subtract(1.0, hidden_slope, out=hidden_slope)
            delta_hidden *= hidden_slope
            np.dot(inputs_t, delta_hidden, out=g_hidden)
            # momentum step on every weight at once
            wide.velocity *= momentum
            wide.velocity -= wide.grads
            wide.params += wide.velocity


class NeuralRecogniser(Recogniser):
    """The paper's 65-4-2 back-propagation network (IV.2, Table 1).

    Parameters
    ----------
    n_hidden : int
        Hidden units (Table 1: 4). The inputs (64 pixels on [0, 1] and a bias, Table 1's 65) and
        the two outputs are fixed; the output layer also has a bias weight.
    learning_rate : float
        Back-propagation step size (Table 1: 0.05), applied to the gradient averaged over the
        training patterns (full batch, one update per epoch).
    momentum : float
        Momentum coefficient on [0, 1) (Table 1: 0.90).
    n_epochs : int
        Full-batch training epochs (Table 1: 100,000).
    activation : {"logistic", "tanh"}
        Hidden-unit activation; the paper does not say, so the default is the logistic sigmoid of
        classic back-propagation. The outputs are logistic either way.
    init_scale : float
        Initial weights are drawn uniform on ``[-init_scale, init_scale]``.
    presence_threshold : float
        The ball is seen when the presence output is at least this.
    seed : int
        Seed of the initial weights; the same seed gives the same weights, bit for bit.

    Attributes
    ----------
    hidden_weights_ : numpy.ndarray of float64, shape (n_pixels + 1, n_hidden)
        Input-to-hidden weights, one row per pixel of :attr:`camera` (65 rows on the K213); the
        last row is the bias.
    output_weights_ : numpy.ndarray of float64, shape (n_hidden + 1, 2)
        Hidden-to-output weights; the last row is the bias. Column 0 presence, column 1 position.
    training_error_ : float
        Mean squared error of the trained outputs on the training set after the last epoch.
    """

    name: ClassVar[str] = "neural"
    learns: ClassVar[bool] = True
    camera_rule: ClassVar[str] = CAMERA_FITTED
    camera_refusal: ClassVar[str] = (
        "the paper's 65-4-2 network has one input per pixel of the camera it was fitted on"
    )

    def __init__(
        self,
        *,
        n_hidden: int = TABLE_1.n_hidden,
        learning_rate: float = TABLE_1.learning_rate,
        momentum: float = TABLE_1.momentum,
        n_epochs: int = TABLE_1.n_epochs,
        activation: str = "logistic",
        init_scale: float = 0.5,
        presence_threshold: float = 0.5,
        seed: int = 0,
    ) -> None:
        self.n_hidden = n_hidden
        self.learning_rate = learning_rate
        self.momentum = momentum
        self.n_epochs = n_epochs
        self.activation = activation
        self.init_scale = init_scale
        self.presence_threshold = presence_threshold
        self.seed = seed
        self.check_params()

    # -- hyper-parameters -------------------------------------------------------------------
    def check_params(self) -> None:
        """Check every hyper-parameter of Table 1 and ours."""

        as_count(self.n_hidden, f"{self.name}: n_hidden", minimum=1, maximum=LIMITS.max_units)
        as_count(self.n_epochs, f"{self.name}: n_epochs", minimum=1, maximum=LIMITS.max_epochs)
        check_number(self.name, "learning_rate", self.learning_rate, minimum=0.0, strict=True)
        check_number(self.name, "init_scale", self.init_scale, minimum=0.0, strict=True)
        check_number(
            self.name,
            "presence_threshold",
            self.presence_threshold,
            minimum=0.0,
            maximum=1.0,
            meaning="the presence output is a probability",
        )
        if check_number(self.name, "momentum", self.momentum, minimum=0.0) >= 1.0:
            raise InputError(f"{self.name}: momentum must lie in [0, 1); got {self.momentum!r}")
        if self.activation not in ACTIVATIONS:
            raise InputError(
                f"{self.name}: activation must be one of {ACTIVATIONS}; got {self.activation!r}"
            )
        as_seed(self.seed, f"{self.name}: seed")

    #: The two weight matrices, (P + 1, H) and (H + 1, 2) for P pixels, and the training error.
    state_fields: ClassVar[dict[str, StateField]] = {
        "hidden_weights_": StateField(shape=("n_inputs", "n_hidden")),
        "output_weights_": StateField(shape=("n_hidden_bias", N_OUTPUTS)),
        "training_error_": StateField(low=0.0),
    }

    def state_sizes(self) -> dict[str, int]:
        """``n_inputs`` (the camera's pixels and a bias), ``n_hidden`` and ``n_hidden_bias``
        (H + 1) of the weight shapes."""
        return {
            "n_inputs": self.camera.n_pixels + 1,
            "n_hidden": int(self.n_hidden),
            "n_hidden_bias": int(self.n_hidden) + 1,
        }

    def _initial_weights(self, seed: int) -> tuple[np.ndarray, np.ndarray]:
        rng = np.random.default_rng(seed)
        scale = self.init_scale
        hidden = rng.uniform(-scale, scale, size=(self.camera.n_pixels + 1, self.n_hidden))
        output = rng.uniform(-scale, scale, size=(self.n_hidden + 1, N_OUTPUTS))
        return hidden, output

    # -- learning ---------------------------------------------------------------------------
    def _train(self, x: np.ndarray, labels: np.ndarray, seeds: Sequence[int]) -> list[dict]:
        """Train one network per seed; return each one's learned state."""
        self.check_params()
        if x.shape[0] == 0:
            raise InputError(f"{self.name}: fit needs at least one frame")
        inputs = _with_bias(x)
        targets, error_mask = ball_targets(labels)
        initial = [self._initial_weights(int(seed)) for seed in seeds]
        hidden, output = train_backprop(
            inputs,
            targets,
            error_mask,
            np.stack([h for h, _ in initial]),
            np.stack([o for _, o in initial]),
            learning_rate=float(self.learning_rate),
            momentum=float(self.momentum),
            n_epochs=int(self.n_epochs),
            activation=self.activation,
        )
        states = []
        for net in range(len(seeds)):
            outputs = self._forward(inputs, hidden[net], output[net])
            squared = error_mask * (outputs - targets) ** 2
            states.append(
                {
                    "hidden_weights_": hidden[net],
                    "output_weights_": output[net],
                    "training_error_": float(squared.sum() / error_mask.sum()),
                }
            )
        return states

    def _fit(self, scanlines: np.ndarray, labels: np.ndarray) -> None:
        (state,) = self._train(scanlines, labels, [self.seed])
        vars(self).update(state)

    def fit_many(
        self, seeds: Sequence[int], scanlines: object, labels: object, camera: object = None
    ) -> list[NeuralRecogniser]:
        """Fit one network per seed in a single batched training run.

        Parameters
        ----------
        seeds : sequence of int
            One seed per network.
        scanlines : array_like, shape (N, n_pixels)
            Integer grey levels 0..max_level or floats on [0, 1].
        labels : array_like of int, shape (N, n_pixels)
            Per-pixel label codes.
        camera : LineCameraSpec or str, optional
            The camera of the frames (default the K213).

        Returns
        -------
        list of NeuralRecogniser
            Fitted recognisers in the order of ``seeds``, each with this one's hyper-parameters
            and its own ``seed``; ``self`` is not changed. Each agrees with ``fit`` of the same
            seed to rounding (the wider matrix products may sum in another order).
        """
        seeds = list(seeds)
        if not seeds:
            raise InputError(f"{self.name}: fit_many needs at least one seed")
        camera = as_camera(camera)
        x = as_scanlines(scanlines, camera=camera)
        y = as_labels(labels, n_frames=x.shape[0], camera=camera)
        trainer = type(self)(**self.get_params())
        trainer.camera = camera
        fitted = []
        for seed, state in zip(seeds, trainer._train(x, y, seeds), strict=True):
            model = type(self)(**{**self.get_params(), "seed": int(seed)})
            model.camera = camera
            vars(model).update(state)
            fitted.append(model)
        return fitted

    # -- prediction -------------------------------------------------------------------------
    def _forward(
        self, inputs: np.ndarray, hidden_weights: np.ndarray, output_weights: np.ndarray
    ) -> np.ndarray:
        # (N, P + 1) @ (P + 1, H) -> (N, H); append bias -> (N, H + 1) @ (H + 1, 2) -> (N, 2)
        hidden = _hidden_activation(inputs @ hidden_weights, self.activation)
        return expit(_with_bias(hidden) @ output_weights)

    def network_outputs(self, scanlines: object) -> np.ndarray:
        """Raw outputs of the trained network.

        Parameters
        ----------
        scanlines : array_like, shape (n_pixels,) or (N, n_pixels)
            Frames of :attr:`camera`: integer grey levels 0..max_level or floats on [0, 1].

        Returns
        -------
        numpy.ndarray of float64, shape (N, 2)
            Column 0 presence on (0, 1), column 1 position (centre pixel / (n_pixels - 1)) on
            (0, 1).
        """
        if not self.is_fitted():
            raise NotFittedError(f"{self.name} must be fitted before network_outputs")
        x = as_scanlines(scanlines, camera=self.camera)
        return self._forward(_with_bias(x), self.hidden_weights_, self.output_weights_)

    def _predict(self, scanlines: np.ndarray, camera: LineCameraSpec) -> Percept:
        outputs = self._forward(_with_bias(scanlines), self.hidden_weights_, self.output_weights_)
        seen = outputs[:, _PRESENCE] >= self.presence_threshold
        centre = outputs[:, _POSITION] * (camera.n_pixels - 1)
        return Percept(ball_seen=seen, ball_centre=np.where(seen, centre, np.nan), camera=camera)
