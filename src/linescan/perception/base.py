"""The contract every recogniser keeps (scikit-learn's estimator shape).

Hyper-parameters are constructor keywords, stored as given; ``fit`` stores what it learns in
attributes ending with ``_``; ``predict`` returns a :class:`~linescan.representations.Percept`.
A recogniser saves to and loads from JSON, never pickle; loading treats the file as data: only
the learned attributes a class declares in :attr:`Recogniser.state_fields` are accepted, each
with its type, shape and bounds.

Every recogniser knows its camera (:attr:`Recogniser.camera`, a
:class:`~linescan.cameras.LineCameraSpec`): the one it was fitted on, which its model file
records. ``predict(scanlines, camera=...)`` reads another camera's frames as its
:attr:`~Recogniser.camera_rule` says: methods whose parameters are physical (angles, fractions
of the field of view, normalised grey levels) convert them for the camera at hand; a method
fitted at one camera's angular pitch may resample the frames onto it
(:data:`CAMERA_RESAMPLE`); one with an input per pixel refuses another pixel count.
"""

from __future__ import annotations

import inspect
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from linescan.cameras import (
    K213,
    LineCameraSpec,
    as_camera,
    camera_from_dict,
    pixel_map,
    resample_scanlines,
    same_geometry,
)
from linescan.errors import DataFileError, InputError, NotFittedError
from linescan.files import atomic_write
from linescan.limits import LIMITS
from linescan.perception.distance import (
    DEFAULT_BALL_DISTANCE,
    BallDistanceSpec,
    attach_ball_distance,
)
from linescan.representations.percept import Percept
from linescan.validation import Number, as_array, as_labels, as_number, as_scanlines

__all__ = [
    "CAMERA_ANY",
    "CAMERA_FITTED",
    "CAMERA_RESAMPLE",
    "CAMERA_RULES",
    "FORMAT",
    "READABLE_FORMATS",
    "Recogniser",
    "StateField",
    "check_number",
    "resampling_camera",
]

#: The ``format`` tag written into every saved recogniser (its number is the format version).
FORMAT = "linescan-recogniser/3"
#: Tags that load: version 1 files (before the package version was recorded) and version 2
#: files (before the camera was recorded: they are of the K213) read as well.
READABLE_FORMATS = ("linescan-recogniser/1", "linescan-recogniser/2", FORMAT)
#: The top-level keys of a model file.
_FILE_KEYS = {"format", "linescan_version", "method", "params", "state", "camera"}

#: Camera rule: the method's parameters are physical, so it reads any camera's frames.
CAMERA_ANY = "any"
#: Camera rule: the method reads the frames of the camera it was fitted on only.
CAMERA_FITTED = "fitted"
#: Camera rule: another camera's frames are resampled onto the fitted camera's angular pitch
#: (:func:`resampling_camera`), read in windows of the fitted camera's width, and the labels
#: mapped back to the camera's pixels.
CAMERA_RESAMPLE = "resample"
#: The rules a recogniser class may declare.
CAMERA_RULES = (CAMERA_ANY, CAMERA_FITTED, CAMERA_RESAMPLE)

#: The dtypes an array of a model file may say it has (what ``str(array.dtype)`` writes).
_JSON_DTYPES = ("float64", "float32", "int64", "int32", "int16", "int8", "uint8")
#: The array kinds a saved state may hold, by the dtype stored.
_STATE_DTYPES = {"float": np.float64, "int": np.int64}
#: Longest text a ``kind="str"`` state field may hold.
_MAX_STATE_TEXT = 256


@dataclass(frozen=True)
class StateField:
    """One learned attribute as a model file may hold it.

    Attributes
    ----------
    shape : tuple of int or str
        ``()`` for a number; otherwise the array's shape, each entry a size or the name of a
        size that :meth:`Recogniser.state_sizes` gives (``("n_rules", "n_features")``).
    kind : {"float", "int", "str"}
        What the numbers are; ``"str"``: a short text (at most 256 characters, shape ``()``),
        such as the label set a model scores.
    low, high : float
        Bounds every value must lie in (finite always; ``±LIMITS.max_state_magnitude`` by
        default).
    """

    shape: tuple[int | str, ...] = ()
    kind: str = "float"
    low: float = -LIMITS.max_state_magnitude
    high: float = LIMITS.max_state_magnitude

    def parse(self, value: Any, name: str, sizes: dict[str, int]) -> Any:
        """The attribute's value from its JSON form; ``InputError`` naming ``name`` otherwise."""
        expected = tuple(sizes[d] if isinstance(d, str) else d for d in self.shape)
        if self.kind == "str":
            if not isinstance(value, str) or len(value) > _MAX_STATE_TEXT:
                raise InputError(f"{name} must be a text of at most {_MAX_STATE_TEXT} characters")
            return value
        dtype = _STATE_DTYPES[self.kind]
        if expected == ():
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(f"{name} must be a number; got {type(value).__name__}")
            arr = np.asarray(value, dtype=np.float64)
        else:
            if not isinstance(value, dict) or set(value) != {"ndarray", "dtype"}:
                raise InputError(f"{name} must be an array ({{'ndarray': ..., 'dtype': ...}})")
            if value["dtype"] not in _JSON_DTYPES:
                raise InputError(f"{name} has a malformed dtype {str(value['dtype'])[:20]!r}")
            arr = as_array(value["ndarray"], name)
            if arr.dtype == bool or not np.issubdtype(arr.dtype, np.number):
                raise InputError(f"{name} must hold numbers; got {arr.dtype}")
            if arr.shape != expected:
                raise InputError(f"{name} must have shape {expected}; got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise InputError(f"{name} must hold finite numbers")
        if arr.size and (arr.min() < self.low or arr.max() > self.high):
            raise InputError(f"{name} must lie in [{self.low:g}, {self.high:g}]")
        if self.kind == "int" and not np.all(arr == np.round(arr)):
            raise InputError(f"{name} must hold integers")
        if expected == ():
            return int(arr) if self.kind == "int" else float(arr)
        return arr.astype(dtype)


def _to_json_value(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return {"ndarray": value.tolist(), "dtype": str(value.dtype)}
    if isinstance(value, np.generic):
        return value.item()
    return value


def _shown(keys: list[str], most: int = 5, width: int = 30) -> str:
    """A list of a file's keys for a message, cut short (a hostile file may hold thousands)."""
    cut = [k if len(k) <= width else k[: width - 3] + "..." for k in keys[:most]]
    return str(cut) + (f" and {len(keys) - most} more" if len(keys) > most else "")


#: Most entries of a hyper-parameter that is a list (a network's dilations, say).
_MAX_PARAM_ITEMS = 64


def _param_value(key: str, value: Any) -> Any:
    """A hyper-parameter from a file: a JSON number, string, boolean or null, or a flat list of
    those (read as a tuple, at most 64 entries); nothing nested deeper."""
    scalar = bool | int | float | str
    if value is None or isinstance(value, scalar):
        return value
    if (
        isinstance(value, list)
        and len(value) <= _MAX_PARAM_ITEMS
        and all(isinstance(v, scalar) for v in value)
    ):
        return tuple(value)
    raise InputError(
        f"parameter {key!r} must be a number, string, boolean or null, or a flat list of at most"
        f" {_MAX_PARAM_ITEMS} of them"
    )


def check_number(
    owner: str,
    name: str,
    value: object,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    strict: bool = False,
    meaning: str = "",
) -> float:
    """Hyper-parameter ``name`` of recogniser ``owner``: a finite number in
    ``[minimum, maximum]`` (``strict`` excludes ``minimum``), as a float.

    The declared check :class:`linescan.validation.Number`; the message starts with
    ``"owner: name"`` and gives ``meaning`` beside a maximum. Raises
    :class:`~linescan.errors.InputError`.
    """
    label = f"{owner}: {name}"
    Number(minimum, maximum, above=strict, meaning=meaning)(value, label)
    return as_number(value, label)


def resampling_camera(camera: LineCameraSpec, model: LineCameraSpec) -> LineCameraSpec:
    """The camera at ``model``'s angular pitch that covers ``camera``'s field of view.

    Its pixels have the image-plane width of ``model``'s (the same pinhole pitch); it has as
    many as it takes to span ``camera``'s field (at least ``model.n_pixels``, so that a window of
    the model's width fits; a narrower camera's frame is then widened by its border pixels).
    """
    plane_pitch = math.tan(model.fov / 2.0) / (model.n_pixels / 2.0)
    n_pixels = max(model.n_pixels, math.ceil(2.0 * math.tan(camera.fov / 2.0) / plane_pitch))
    fov = 2.0 * math.atan(n_pixels * plane_pitch / 2.0)
    return LineCameraSpec(n_pixels, fov, model.grey_levels, name=f"{model.name}-pitch")


def _window_starts(n_pixels: int, width: int) -> np.ndarray:
    """First pixels of windows of ``width`` over ``n_pixels`` (≥ width), overlapping by half."""
    if n_pixels == width:
        return np.zeros(1, dtype=np.int64)
    count = math.ceil((n_pixels - width) / (width / 2.0)) + 1
    return np.rint(np.linspace(0, n_pixels - width, count)).astype(np.int64)


class Recogniser:
    """Base class of the recognisers.

    Subclasses set ``name`` (the name used on the command line and in results; a property where
    it depends on the hyper-parameters, as for the fuzzy versions), implement
    :meth:`_predict` on validated float scanlines of shape (N, camera.n_pixels) and the camera
    that took them, and, if they learn, :meth:`_fit`, which stores what it learns in attributes
    ending with ``_`` (reading the camera of the frames from :attr:`camera`).

    :attr:`camera_rule` says how the class reads frames of a camera other than :attr:`camera`
    (:data:`CAMERA_ANY`, :data:`CAMERA_FITTED` with :attr:`camera_refusal` saying why,
    :data:`CAMERA_RESAMPLE`).

    A recogniser that learns declares those attributes in :attr:`state_fields`, one
    :class:`StateField` each (type, shape, bounds); named sizes in a shape come from
    :meth:`state_sizes`. Loading a model file accepts exactly the declared attributes, checks
    each against its field before any is set, then calls :meth:`check_state` for what spans
    several (thresholds in order). For example::

        state_fields = {
            "weights_": StateField(shape=("n_inputs", "n_hidden")),
            "training_error_": StateField(low=0.0),
        }

        def state_sizes(self):
            return {"n_inputs": 65, "n_hidden": self.n_hidden}

    ``fit`` is all or nothing: if ``_fit`` raises, the learned attributes are put back as they
    were before the call.
    """

    name: ClassVar[str] = ""
    #: Whether ``fit`` learns anything (and ``predict`` needs it first).
    learns: ClassVar[bool] = False
    #: The learned attributes a model file may hold (all of them, for a recogniser that learns).
    state_fields: ClassVar[dict[str, StateField]] = {}
    #: The ball and camera the distance of a predicted ball extent is read with (the camera's
    #: numbers are replaced by those of the frames' camera).
    ball_distance: ClassVar[BallDistanceSpec] = DEFAULT_BALL_DISTANCE
    #: How frames of a camera other than :attr:`camera` are read (:data:`CAMERA_RULES`).
    camera_rule: ClassVar[str] = CAMERA_ANY
    #: For :data:`CAMERA_FITTED`: why another camera's frames cannot be read.
    camera_refusal: ClassVar[str] = ""
    #: The camera the recogniser was fitted on (or, for one that learns nothing, last fitted
    #: for); set by :meth:`fit` and by loading, the default of :meth:`predict`.
    camera: LineCameraSpec = K213

    # -- hyper-parameters -------------------------------------------------------------------
    @classmethod
    def _param_names(cls) -> list[str]:
        signature = inspect.signature(cls.__init__)
        return [
            p.name
            for p in signature.parameters.values()
            if p.name != "self" and p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)
        ]

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """Hyper-parameters as given to the constructor."""
        return {name: getattr(self, name) for name in self._param_names()}

    def set_params(self, **params: Any) -> Recogniser:
        """Set hyper-parameters, checked by :meth:`check_params` as the constructor's are.

        Raises
        ------
        InputError
            On an unknown name or a value :meth:`check_params` refuses; the recogniser keeps
            the values it had.
        """
        valid = set(self._param_names())
        unknown = [key for key in params if key not in valid]
        if unknown:
            raise InputError(f"{type(self).__name__} has no parameter {unknown[0]!r}")
        before = {key: getattr(self, key) for key in params}
        for key, value in params.items():
            setattr(self, key, value)
        try:
            self.check_params()
        except BaseException:
            for key, value in before.items():
                setattr(self, key, value)
            raise
        return self

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"

    # -- learned state ----------------------------------------------------------------------
    def check_params(self) -> None:
        """Raise :class:`~linescan.errors.InputError` on a bad hyper-parameter.

        The one check of the hyper-parameters: called at the end of each recogniser's
        constructor, by :meth:`set_params`, :meth:`fit`, :meth:`predict` and when a model file
        is loaded, so that a value is refused wherever it comes from, with the same words.
        Sizes that decide memory are bounded by :data:`~linescan.limits.LIMITS`. Subclasses
        extend it.
        """

    def state_sizes(self) -> dict[str, int]:
        """Sizes named in the shapes of :attr:`state_fields`, from the hyper-parameters."""
        return {}

    def check_state(self) -> None:
        """Raise ``ValueError`` when the learned state cannot be what ``fit`` makes.

        The base class checks that the learned attributes are exactly :attr:`state_fields`
        (once fitted) and that each passes its :class:`StateField`. Called when loading a saved
        recogniser; subclasses extend it (calling this first) with checks across attributes.
        """
        found = self.learned_state()
        if not found and not self.learns:
            return
        expected = set(self.state_fields)
        if set(found) != expected:
            raise InputError(
                f"{self.name}: learned state must be {sorted(expected)}; got {sorted(found)}"
            )
        sizes = self.state_sizes()
        for key, field in self.state_fields.items():
            field.parse(_to_json_value(found[key]), f"{self.name}: {key}", sizes)

    def learned_state(self) -> dict[str, Any]:
        """Attributes ending with ``_`` (what ``fit`` learned)."""
        return {k: v for k, v in vars(self).items() if k.endswith("_") and not k.startswith("_")}

    def is_fitted(self) -> bool:
        """Whether the recogniser can predict (always true for those that learn nothing)."""
        return not self.learns or bool(self.learned_state())

    # -- the contract -----------------------------------------------------------------------
    def fit(self, scanlines: object, labels: object = None, camera: object = None) -> Recogniser:
        """Learn from labelled frames (a no-op but for validation where nothing is learned).

        Parameters
        ----------
        scanlines : array_like, shape (N, n_pixels)
            Integer grey levels 0..max_level or floats on [0, 1].
        labels : array_like of int, shape (N, n_pixels), optional
            Per-pixel label codes; required by recognisers that learn.
        camera : LineCameraSpec or str, optional
            The camera of the frames (default the K213); it becomes :attr:`camera`, except for
            a recogniser that learns nothing and keeps its model's camera (the shipped pixel
            network).

        Returns
        -------
        Recogniser
            ``self``.
        """
        self.check_params()
        camera = as_camera(camera)
        x = as_scanlines(scanlines, camera=camera)
        y = None if labels is None else as_labels(labels, n_frames=x.shape[0], camera=camera)
        if not self.learns:
            if self.camera_rule == CAMERA_ANY:
                self.camera = camera
            return self
        if y is None:
            raise InputError(f"{self.name} learns from labels; fit needs labels")
        before = self.learned_state()
        camera_before = vars(self).get("camera")
        try:
            self.camera = camera
            self._fit(x, y)
        except BaseException:
            # Not half-fitted: what an earlier fit learned, or nothing, as before the call.
            for key in self.learned_state():
                delattr(self, key)
            vars(self).update(before)
            vars(self).pop("camera")
            if camera_before is not None:
                self.camera = camera_before
            raise
        return self

    def predict(self, scanlines: object, camera: object = None) -> Percept:
        """Recognise the objects in a batch of frames.

        Parameters
        ----------
        scanlines : array_like, shape (n_pixels,) or (N, n_pixels)
            Integer grey levels 0..max_level or floats on [0, 1]; one frame is a batch of one.
        camera : LineCameraSpec or str, optional
            The camera that took them (default :attr:`camera`, the one fitted on).

        Returns
        -------
        Percept
            The answer for each of the N frames, in ``camera``'s pixels; where it gives a ball
            extent, with the ball's distance and distance class read from it
            (:mod:`linescan.perception.distance`).

        Raises
        ------
        InputError
            On scanlines that are not of ``camera``, or a camera this method cannot read
            (:attr:`camera_rule`), saying why.
        """
        return self._recognise(scanlines, camera)

    def _recognise(
        self,
        scanlines: object,
        camera: object = None,
        label: Callable[[np.ndarray, np.ndarray, LineCameraSpec], Percept] | None = None,
    ) -> Percept:
        """:meth:`predict`'s steps, the validated frames labelled by :meth:`_predict`, or by
        ``label(frames, rows, camera)``: frames of a camera this method reads as it is, ``rows``
        the scanline each comes from (one frame per scanline, or one per window of a resampled
        one, in order)."""
        if not self.is_fitted():
            raise NotFittedError(f"{self.name} must be fitted before predict")
        self.check_params()
        camera = self.camera if camera is None else as_camera(camera)
        x = as_scanlines(scanlines, camera=camera)
        if self.camera_rule == CAMERA_ANY or same_geometry(camera, self.camera):
            if label is None:
                percept = self._predict(x, camera)
            else:
                percept = label(x, np.arange(x.shape[0]), camera)
        elif self.camera_rule == CAMERA_RESAMPLE:
            percept = self._predict_resampled(x, camera, label)
        else:
            raise InputError(
                f"{self.name} was fitted on camera {self.camera.describe()} and cannot read"
                f" {camera.describe()}: {self.camera_refusal}; fit it on frames of that camera"
            )
        percept = replace(percept, camera=camera)
        return attach_ball_distance(percept, self.ball_distance.for_camera(camera))

    def _predict_resampled(
        self,
        scanlines: np.ndarray,
        camera: LineCameraSpec,
        label: Callable[[np.ndarray, np.ndarray, LineCameraSpec], Percept] | None = None,
    ) -> Percept:
        """:data:`CAMERA_RESAMPLE`: the frames at the fitted camera's pitch, read window by
        window, the labels of each pixel from the window it lies deepest in, mapped back. The
        windows are labelled by :meth:`_predict`, or by ``label`` (see :meth:`_recognise`)."""
        model = self.camera
        virtual = resampling_camera(camera, model)
        wide = resample_scanlines(scanlines, camera, virtual)  # (N, V)
        width = model.n_pixels
        starts = _window_starts(virtual.n_pixels, width)  # (W,)
        windows = wide[:, starts[:, np.newaxis] + np.arange(width)]  # (N, W, width)
        if label is None:
            labels = self._predict(windows.reshape(-1, width), model).labels
        else:
            rows = np.repeat(np.arange(scanlines.shape[0]), starts.size)
            labels = label(windows.reshape(-1, width), rows, model).labels
        if labels is None:
            raise InputError(f"{self.name} gives no labels, so it cannot resample a camera")
        pixel = np.arange(virtual.n_pixels)
        depth = np.minimum(pixel - starts[:, np.newaxis], starts[:, np.newaxis] + width - 1 - pixel)
        owner = np.argmax(depth, axis=0)  # (V,): the window each virtual pixel lies deepest in
        stitched = labels.reshape(-1, starts.size, width)[:, owner, pixel - starts[owner]]
        return Percept.from_labels(stitched[:, pixel_map(virtual, camera)], camera=camera)

    def _fit(self, scanlines: np.ndarray, labels: np.ndarray) -> None:
        raise NotImplementedError

    def _predict(self, scanlines: np.ndarray, camera: LineCameraSpec) -> Percept:
        raise NotImplementedError

    # -- files ------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description: method name, hyper-parameters and learned state."""
        from linescan import __version__

        return {
            "format": FORMAT,
            "linescan_version": __version__,
            "method": self.name,
            "camera": self.camera.to_dict(),
            "params": {k: _to_json_value(v) for k, v in self.get_params().items()},
            "state": {k: _to_json_value(v) for k, v in self.learned_state().items()},
        }

    def save(self, path: str | Path) -> None:
        """Write the recogniser to a JSON file (written whole, or not at all)."""
        text = json.dumps(self.to_dict(), indent=1)
        with atomic_write(path, "w") as handle:
            handle.write(text + "\n")

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "<dict>") -> Recogniser:
        """Rebuild a recogniser of this class from :meth:`to_dict` output.

        A file without a ``camera`` (format 1 and 2) is of the K213.

        Raises
        ------
        DataFileError
            Naming ``source``, when the parameters, the camera or the learned state are
            malformed.
        """
        unknown = sorted(set(data) - _FILE_KEYS)
        if unknown:
            raise DataFileError(
                source, f"holds unknown keys {_shown(unknown)}; known {sorted(_FILE_KEYS)}"
            )
        params, state = data.get("params", {}), data.get("state", {})
        if not isinstance(params, dict) or not isinstance(state, dict):
            raise DataFileError(source, "'params' and 'state' must be JSON objects")
        try:
            obj = cls(**{k: _param_value(k, v) for k, v in params.items()})
            obj.check_params()
        except (TypeError, ValueError) as exc:
            raise DataFileError(source, f"bad parameters: {exc}") from None
        if data.get("method") != obj.name:
            raise DataFileError(source, f"holds method {data.get('method')!r}, not {obj.name!r}")
        if "camera" in data:
            obj.camera = camera_from_dict(data["camera"], source)
        declared = cls.state_fields
        unknown = sorted(set(state) - set(declared))
        if unknown:
            known = sorted(declared) or "none"
            raise DataFileError(
                source, f"state keys {_shown(unknown)} are not {obj.name}'s (known: {known})"
            )
        if obj.learns and not state:
            raise DataFileError(source, f"{obj.name} needs fitting but the file holds no state")
        missing = sorted(set(declared) - set(state))
        if missing:
            raise DataFileError(source, f"state lacks {missing}")
        try:
            sizes = obj.state_sizes()
            # Every value parsed before any is set: a bad file leaves nothing behind.
            parsed = {k: field.parse(state[k], k, sizes) for k, field in declared.items()}
            vars(obj).update(parsed)
            obj.check_state()
        except (TypeError, ValueError) as exc:
            raise DataFileError(source, f"bad learned state: {exc}") from None
        return obj
