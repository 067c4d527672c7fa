"""A learned controller: an MLP policy from a JSON file, run with numpy alone.

:class:`PolicyPlayer` has :class:`~linescan.behaviour.player.Player`'s interface (``reset``,
``step(observation, percept) -> MotionRequest`` over B robots): it encodes what perception gives
(:class:`~linescan.behaviour.features.PerceptFeatures`, the encoder the Gymnasium environment's
``observe="percept"`` trained it on), runs the network and asks for the wheel speeds it answers
(shares of the top speed, clipped to [-1, 1], as the environment clips its actions).

A policy file (:data:`POLICY_FORMAT`, written by ``linescan learn``) is JSON and is read without
running code. It holds exactly :data:`POLICY_KEYS`: the observation it was trained on
(``observe``: ``"percept"``; ``perceive``: ``"best"`` or ``"truth"``; ``features``: the names of
the input columns, which must be :data:`~linescan.behaviour.features.PERCEPT_FEATURES`), the
hidden layers' activation and the layers (``weight`` of shape (out, in), ``bias`` of (out,)),
whose shapes must chain from the features to the two wheels. Every value is finite and within
``LIMITS.max_state_magnitude``; the file within ``LIMITS.max_model_bytes``; the layers within
``LIMITS.max_layers`` and their widths within ``LIMITS.max_units``.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from linescan.behaviour.config import DEFAULT_BEHAVIOUR, BehaviourConfig
from linescan.behaviour.features import PERCEIVERS, PERCEPT_FEATURES, PerceptFeatures
from linescan.errors import DataFileError, InputError
from linescan.files import atomic_write, parse_json, read_json
from linescan.limits import LIMITS
from linescan.representations.percept import Percept
from linescan.representations.robot import (
    MotionRequest,
    Observation,
    PitchDescription,
    RobotDescription,
)
from linescan.validation import as_number, as_seed

__all__ = [
    "ACTIVATIONS",
    "MATCH_NOISE",
    "POLICIES_PACKAGE",
    "POLICY_FORMAT",
    "POLICY_KEYS",
    "SHIPPED_POLICY",
    "Policy",
    "PolicyPlayer",
    "load_policy",
    "load_shipped_policy",
]

#: The format tag of a policy file.
POLICY_FORMAT = "linescan-policy/1"

#: The keys of a policy file, every one required.
POLICY_KEYS = frozenset(
    {"format", "linescan_version", "observe", "perceive", "features", "activation", "layers"}
)

#: The hidden layers' activations a file may name.
ACTIVATIONS = ("tanh", "relu")

#: The package that holds the shipped policy files.
POLICIES_PACKAGE = "linescan.behaviour.policies"

#: The shipped policy (``linescan learn``, see ``docs/learning.md``) inside
#: :data:`POLICIES_PACKAGE`.
SHIPPED_POLICY = "ppo-percept.json"

#: Spread of the Gaussian noise the ``policy`` match condition adds to the policy's wheel
#: speeds (a share of the top speed): the policy trained sampling around its mean action, and
#: its mean alone gets caught against walls (docs/learning.md). One value, tried once.
MATCH_NOISE = 0.3

_ACTIONS = 2


@dataclass(frozen=True, eq=False)
class Policy:
    """An MLP policy: the deterministic action of a trained actor.

    Attributes
    ----------
    weights : tuple of numpy.ndarray of float64, each (out, in)
    biases : tuple of numpy.ndarray of float64, each (out,)
    activation : {"tanh", "relu"}
        Of the hidden layers; the last layer is linear.
    perceive : {"best", "truth"}
        What the observation was perceived with in training.
    """

    weights: tuple[np.ndarray, ...]
    biases: tuple[np.ndarray, ...]
    activation: str = "tanh"
    perceive: str = "best"

    def act(self, features: np.ndarray) -> np.ndarray:
        """Wheel speeds as shares of the top speed, (B, 2) in [-1, 1], of feature rows (B, F)."""
        x = np.asarray(features, dtype=np.float64)
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            x = x @ w.T + b
            if i < last:
                x = np.tanh(x) if self.activation == "tanh" else np.maximum(x, 0.0)
        return np.clip(x, -1.0, 1.0)

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready contents of its file."""
        from linescan import __version__

        return {
            "format": POLICY_FORMAT,
            "linescan_version": __version__,
            "observe": "percept",
            "perceive": self.perceive,
            "features": list(PERCEPT_FEATURES),
            "activation": self.activation,
            "layers": [
                {"weight": w.tolist(), "bias": b.tolist()}
                for w, b in zip(self.weights, self.biases, strict=True)
            ],
        }

    def save(self, path: str | Path) -> None:
        """Write the policy to a JSON file (written whole, or not at all)."""
        text = _json_text(self.to_dict())
        with atomic_write(path, "w") as handle:
            handle.write(text)

    @classmethod
    def from_dict(cls, data: object, source: str = "<dict>") -> Policy:
        """The policy of a file's contents, checked (see the module's description).

        Raises
        ------
        DataFileError
            Naming ``source`` and what is wrong.
        """

        def bad(problem: str) -> DataFileError:
            return DataFileError(source, problem)

        if not isinstance(data, dict):
            raise bad("is not a policy file (a JSON object)")
        if data.get("format") != POLICY_FORMAT:
            raise bad(f"has format {data.get('format')!r}, not {POLICY_FORMAT!r}")
        unknown, missing = sorted(set(data) - POLICY_KEYS), sorted(POLICY_KEYS - set(data))
        if unknown:
            raise bad(f"holds unknown keys {unknown}; known {sorted(POLICY_KEYS)}")
        if missing:
            raise bad(f"lacks {missing}")
        if data["observe"] != "percept":
            raise bad(f"was trained on observe={data['observe']!r}; a player needs 'percept'")
        if data["perceive"] not in PERCEIVERS:
            raise bad(f"perceive must be one of {', '.join(PERCEIVERS)}; got {data['perceive']!r}")
        if data["features"] != list(PERCEPT_FEATURES):
            raise bad(
                "its features are not this linescan's observation layout"
                f" ({len(PERCEPT_FEATURES)} names of linescan.behaviour.features.PERCEPT_FEATURES)"
            )
        if data["activation"] not in ACTIVATIONS:
            raise bad(
                f"activation must be one of {', '.join(ACTIVATIONS)}; got {data['activation']!r}"
            )
        weights, biases = _layers(data["layers"], bad)
        return cls(weights, biases, str(data["activation"]), str(data["perceive"]))


def _json_text(data: dict[str, Any]) -> str:
    """A policy's file text (same weights, same bytes)."""
    return json.dumps(data, indent=1) + "\n"


def _matrix(value: object, shape: tuple[int, ...], name: str, bad: Any) -> np.ndarray:
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise bad(f"{name} must be an array of numbers") from None
    if array.shape != shape:
        raise bad(f"{name} must have shape {shape}; got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise bad(f"{name} holds NaN or infinity")
    if np.any(np.abs(array) > LIMITS.max_state_magnitude):
        raise bad(
            f"{name} holds a value beyond ±{LIMITS.max_state_magnitude:g}"
            " (linescan.limits.LIMITS.max_state_magnitude)"
        )
    return array


def _layers(layers: object, bad: Any) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """The layers' weights and biases, their shapes chained from the features to the wheels."""
    if not isinstance(layers, list) or not layers:
        raise bad("layers must be a non-empty list")
    if len(layers) > LIMITS.max_layers:
        raise bad(
            f"has {len(layers)} layers; at most {LIMITS.max_layers}"
            " (linescan.limits.LIMITS.max_layers)"
        )
    weights, biases, inputs = [], [], len(PERCEPT_FEATURES)
    for i, layer in enumerate(layers):
        name = f"layers[{i}]"
        if not isinstance(layer, dict) or set(layer) != {"weight", "bias"}:
            raise bad(f"{name} must be an object of exactly 'weight' and 'bias'")
        rows = layer["weight"]
        if not isinstance(rows, list):
            raise bad(f"{name}.weight must be an array of numbers")
        outputs = len(rows)
        last = i == len(layers) - 1
        if last and outputs != _ACTIONS:
            raise bad(f"{name} must give the {_ACTIONS} wheel speeds; it has {outputs} rows")
        if not 1 <= outputs <= LIMITS.max_units:
            raise bad(
                f"{name} has {outputs} units; 1..{LIMITS.max_units}"
                " (linescan.limits.LIMITS.max_units)"
            )
        weights.append(_matrix(rows, (outputs, inputs), f"{name}.weight", bad))
        biases.append(_matrix(layer["bias"], (outputs,), f"{name}.bias", bad))
        inputs = outputs
    return tuple(weights), tuple(biases)


def load_policy(path: str | Path) -> Policy:
    """Read a policy file (at most ``LIMITS.max_model_bytes``).

    Raises
    ------
    DataFileError
        Naming the file and what is wrong with it.
    """
    return Policy.from_dict(read_json(path, limit="max_model_bytes"), source=str(path))


@functools.cache
def load_shipped_policy(file: str = SHIPPED_POLICY) -> Policy:
    """The policy the package ships (read once).

    Raises
    ------
    DataFileError
        When the file is missing or malformed.
    """
    source = resources.files(POLICIES_PACKAGE) / file
    try:
        text = source.read_text()
    except OSError as exc:
        raise DataFileError(str(source), f"the shipped policy cannot be read ({exc})") from None
    return Policy.from_dict(parse_json(text, str(source)), source=str(source))


class PolicyPlayer:
    """A learned policy playing B robots (see the module's description).

    Parameters
    ----------
    description : RobotDescription
        The robots' nominal numbers (``Platform.description``).
    pitch : PitchDescription
        The pitch (``Platform.pitch``).
    policy : Policy
        The network (:func:`load_policy`, :func:`load_shipped_policy`).
    config : BehaviourConfig
        The behaviours' tunables the feature encoder reads (the ball memory's numbers).
    noise : float
        Standard deviation of Gaussian noise added to the policy's wheel speeds (shares of the
        top speed, before clipping); 0 plays its mean action.
    seed : int
        Seed of the noise.

    Attributes
    ----------
    features : numpy.ndarray of float32, shape (B, F) or None
        The last feature rows the policy acted on.
    active : None
        A policy runs no named behaviour (a match tally then counts none).
    """

    def __init__(
        self,
        description: RobotDescription,
        pitch: PitchDescription,
        policy: Policy,
        config: BehaviourConfig = DEFAULT_BEHAVIOUR,
        noise: float = 0.0,
        seed: int = 0,
    ) -> None:
        if not isinstance(policy, Policy):
            raise InputError(f"policy must be a Policy; got {type(policy).__name__}")
        self.noise = as_number(noise, "noise", minimum=0.0)
        self.seed = as_seed(seed, "seed")
        self._rng = np.random.default_rng(self.seed)
        self.description = description
        self.policy = policy
        self.encoder = PerceptFeatures(description, pitch, config)
        self.features: np.ndarray | None = None
        self.active: None = None

    def reset(self) -> None:
        """Forget everything believed: the next observation starts a new match."""
        self.encoder.reset()
        self.features = None
        self._rng = np.random.default_rng(self.seed)

    def step(self, observation: Observation, percept: Percept) -> MotionRequest:
        """Encode, run the network and ask for its wheel speeds, (B, 2) m/s.

        Raises
        ------
        InputError
            When the percept has another number of frames than the observation.
        """
        if len(percept) != len(observation):
            raise InputError(f"the percept has {len(percept)} frames for {len(observation)} robots")
        self.features = self.encoder.encode(observation, percept)
        shares = self.policy.act(self.features)
        if self.noise > 0.0:
            shares = np.clip(shares + self._rng.normal(0.0, self.noise, shares.shape), -1.0, 1.0)
        return MotionRequest(shares * self.description.max_wheel_speed)
