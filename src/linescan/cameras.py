"""The line cameras linescan knows: pixel count, field of view and grey depth, and the presets.

A :class:`LineCameraSpec` is what every stage needs to read a scanline: how many pixels it has
(``n_pixels``), the horizontal angle they span (``fov``, radians) and how many grey levels a pixel
takes (``grey_levels``, values ``0 .. grey_levels - 1``). The world renders with it, data files
record it, recognisers convert their physical parameters (angles, fractions of the field of view,
normalised grey levels) with it, and model files say which camera they were fitted on. It knows
nothing of the world, so perception imports it freely.

The presets (``docs/cameras.md`` gives where their numbers come from):

- ``k213``: the Khepera's K213 turret, the paper's camera: 64 pixels, 36°, 256 levels;
- ``tsl1401``: a TSL1401-like 128 × 1 array (63.5 µm pixels, 8.128 mm) behind an 8 mm lens,
  ``2·atan(4.064 / 8)`` ≈ 53.9°, read by an 8-bit ADC;
- ``tsl3301``: a TSL3301-like 102 × 1 array (300 dpi, 84.7 µm pixels, 8.64 mm) with its own
  8-bit ADC, behind a 12 mm lens, ``2·atan(4.32 / 12)`` ≈ 39.6°.

:func:`resample_scanlines` maps a scanline onto another camera's pixels through the pinhole map
(:mod:`linescan.optics`), which lets a method fitted at one camera's angular pitch read another's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from linescan.errors import DataFileError, InputError
from linescan.limits import as_integer
from linescan.optics import angle_to_pixel, pixel_angles, pixel_edges

__all__ = [
    "CAMERAS",
    "K213",
    "MAX_GREY_LEVELS",
    "MAX_PIXELS",
    "TSL1401",
    "TSL3301",
    "LineCameraSpec",
    "as_camera",
    "camera_by_name",
    "camera_from_dict",
    "pixel_map",
    "preset_or_custom",
    "resample_scanlines",
    "same_geometry",
]

#: Most pixels a camera may have (linear arrays stop well short: the TSL1412 has 1536).
MAX_PIXELS = 4096
#: Most grey levels: 8 bits, what a data file's uint8 scanlines hold (a deeper ADC's levels are
#: divided down to 8 bits before they are stored).
MAX_GREY_LEVELS = 256
#: Fewest grey levels: one level would carry no image.
MIN_GREY_LEVELS = 2
#: Fewest pixels: the edge masks and the image thirds need a few.
MIN_PIXELS = 3
#: Longest camera name a file may give.
_MAX_NAME = 40
#: The keys of a camera's JSON description, in the order it is written.
CAMERA_KEYS = ("name", "n_pixels", "fov", "grey_levels")


@dataclass(frozen=True)
class LineCameraSpec:
    """A line camera: what a scanline's pixels and grey levels mean.

    Attributes
    ----------
    n_pixels : int
        Pixels of the scanline, 3..4096; pixel 0 is the left end of the image.
    fov : float
        Horizontal field of view in radians, in (0, π).
    grey_levels : int
        Grey levels of a pixel, 2..256 (values ``0 .. grey_levels - 1``).
    name : str
        What to call it in messages and files; not part of its identity (two cameras with the
        same numbers are the same camera).

    Raises
    ------
    InputError
        On a pixel count, field of view or grey depth out of range, NaN or of the wrong type.
    """

    n_pixels: int
    fov: float
    grey_levels: int = MAX_GREY_LEVELS
    name: str = field(default="custom", compare=False)

    def __post_init__(self) -> None:
        pixels = as_integer(self.n_pixels, "camera n_pixels", MIN_PIXELS, MAX_PIXELS)
        object.__setattr__(self, "n_pixels", pixels)
        levels = as_integer(
            self.grey_levels, "camera grey_levels", MIN_GREY_LEVELS, MAX_GREY_LEVELS
        )
        object.__setattr__(self, "grey_levels", levels)
        if isinstance(self.fov, bool) or not isinstance(self.fov, int | float | np.floating):
            raise InputError(f"camera fov must be a number of radians; got {self.fov!r}")
        fov = float(self.fov)
        if not (math.isfinite(fov) and 0.0 < fov < math.pi):
            raise InputError(f"camera fov must lie in (0, π) radians; got {self.fov!r}")
        object.__setattr__(self, "fov", fov)
        if not isinstance(self.name, str) or not 0 < len(self.name) <= _MAX_NAME:
            raise InputError(f"camera name must be a text of 1..{_MAX_NAME} characters")

    @property
    def max_level(self) -> int:
        """Highest grey level (a pixel on [0, 1] is its level divided by this)."""
        return self.grey_levels - 1

    @property
    def mean_pitch(self) -> float:
        """Mean angle one pixel spans, radians (``fov / n_pixels``)."""
        return self.fov / self.n_pixels

    def describe(self) -> str:
        """``"tsl1401 (128 px, 53.9°, 256 grey levels)"``, for messages."""
        return (
            f"{self.name} ({self.n_pixels} px, {math.degrees(self.fov):.1f}°,"
            f" {self.grey_levels} grey levels)"
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (``fov`` in radians, written exactly)."""
        return {
            "name": self.name,
            "n_pixels": self.n_pixels,
            "fov": self.fov,
            "grey_levels": self.grey_levels,
        }


def camera_from_dict(data: object, source: str = "<dict>") -> LineCameraSpec:
    """A camera from :meth:`LineCameraSpec.to_dict` output, as a file holds it.

    Raises
    ------
    DataFileError
        Naming ``source``, on anything but exactly the keys ``name``, ``n_pixels``, ``fov`` and
        ``grey_levels`` with values a camera may have.
    """
    if not isinstance(data, dict) or set(data) != set(CAMERA_KEYS):
        keys = sorted(data)[:6] if isinstance(data, dict) else type(data).__name__
        raise DataFileError(source, f"camera must be an object of {list(CAMERA_KEYS)}; got {keys}")
    try:
        return LineCameraSpec(
            n_pixels=data["n_pixels"],
            fov=data["fov"],
            grey_levels=data["grey_levels"],
            name=data["name"],
        )
    except InputError as exc:
        raise DataFileError(source, str(exc)) from None


#: The Khepera's K213 turret (the paper's camera).
K213 = LineCameraSpec(n_pixels=64, fov=math.radians(36.0), grey_levels=256, name="k213")
#: A TSL1401-like 128-pixel array (8.128 mm) behind an 8 mm lens, with an 8-bit ADC.
TSL1401 = LineCameraSpec(
    n_pixels=128, fov=2.0 * math.atan(0.5 * 128 * 0.0635 / 8.0), grey_levels=256, name="tsl1401"
)
#: A TSL3301-like 102-pixel array at 300 dpi (8.64 mm) behind a 12 mm lens; its ADC is 8 bits.
TSL3301 = LineCameraSpec(
    n_pixels=102,
    fov=2.0 * math.atan(0.5 * 102 * (25.4 / 300.0) / 12.0),
    grey_levels=256,
    name="tsl3301",
)

#: The presets by name (as ``--camera`` takes them).
CAMERAS: dict[str, LineCameraSpec] = {c.name: c for c in (K213, TSL1401, TSL3301)}


def camera_by_name(name: str) -> LineCameraSpec:
    """The preset called ``name`` (``k213``, ``tsl1401``, ``tsl3301``).

    Raises
    ------
    InputError
        On an unknown name, listing the known ones.
    """
    camera = CAMERAS.get(str(name).lower()) if isinstance(name, str) else None
    if camera is None:
        shown = repr(name) if len(repr(name)) <= 30 else repr(name)[:27] + "..."
        raise InputError(f"unknown camera {shown}; known cameras: {', '.join(CAMERAS)}")
    return camera


def as_camera(camera: object = None) -> LineCameraSpec:
    """The one meaning of a camera argument: None is the K213, a text a preset's name.

    Anything with ``n_pixels``, ``fov`` and ``grey_levels`` (the world's
    :class:`~linescan.world.config.CameraSpec`, a platform's
    :class:`~linescan.representations.RobotDescription`, both of which carry a LineCameraSpec) is
    read as the camera it describes, named as :func:`preset_or_custom` names it.

    Raises
    ------
    InputError
        On an unknown name, or numbers no camera may have.
    """
    if camera is None:
        return K213
    if isinstance(camera, LineCameraSpec):
        return camera
    if isinstance(camera, str):
        return camera_by_name(camera)
    try:
        found = LineCameraSpec(camera.n_pixels, camera.fov, camera.grey_levels)  # type: ignore[attr-defined]
    except AttributeError:
        raise InputError(
            f"a camera is a name ({', '.join(CAMERAS)}) or a LineCameraSpec; got"
            f" {type(camera).__name__}"
        ) from None
    return preset_or_custom(found)


def preset_or_custom(camera: LineCameraSpec) -> LineCameraSpec:
    """The preset with the camera's numbers where there is one, else the camera named "custom".

    A camera's name is not part of its identity: this is the one name a camera of given numbers
    gets where it is described by its numbers only (a world's, a robot's).
    """
    preset = next((c for c in CAMERAS.values() if c == camera), None)
    if preset is not None:
        return preset
    return camera if camera.name == "custom" else replace(camera, name="custom")


def same_geometry(a: LineCameraSpec, b: LineCameraSpec) -> bool:
    """Whether two cameras' pixels look the same way (same count and field of view)."""
    return a.n_pixels == b.n_pixels and a.fov == b.fov


def resample_scanlines(
    scanlines: np.ndarray, source: LineCameraSpec, target: LineCameraSpec
) -> np.ndarray:
    """Scanlines of one camera as another would see the same scene (box average over its cells).

    Each target pixel averages the source image over the target pixel's cell (its two edge rays,
    mapped into the source's continuous pixel coordinate by the pinhole map), the source being
    constant over each of its own cells. Target cells beyond the source's field of view take the
    nearest border pixel. Grey levels are on [0, 1], so the grey depths need not agree.

    Parameters
    ----------
    scanlines : numpy.ndarray of float, shape (N, source.n_pixels)
        Pixels on [0, 1].
    source, target : LineCameraSpec
        The camera of ``scanlines`` and the one to resample to.

    Returns
    -------
    numpy.ndarray of float64, shape (N, target.n_pixels)
    """
    x = np.asarray(scanlines, dtype=np.float64)
    n = source.n_pixels
    # Cell edges of the target in the source's pixel coordinate: pixel i spans [i, i + 1).
    edges = np.clip(angle_to_pixel(pixel_edges(target), source), 0.0, float(n))
    cumulative = np.concatenate([np.zeros((x.shape[0], 1)), np.cumsum(x, axis=1)], axis=1)
    whole = np.minimum(np.floor(edges).astype(np.int64), n - 1)
    part = edges - whole  # (target.n_pixels + 1,), on [0, 1]
    integral = cumulative[:, whole] + part * x[:, whole]  # ∫ of the image from 0 to each edge
    width = np.diff(edges)
    nearest = np.minimum(np.floor(0.5 * (edges[:-1] + edges[1:])).astype(np.int64), n - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.diff(integral, axis=1) / width
    return np.where(width > 0.0, mean, x[:, nearest])


def pixel_map(source: LineCameraSpec, target: LineCameraSpec) -> np.ndarray:
    """For each pixel of ``target``, the ``source`` pixel its centre ray falls in.

    Returns
    -------
    numpy.ndarray of int64, shape (target.n_pixels,)
        Indices into the source's pixels, clipped to the image.
    """
    where = np.floor(angle_to_pixel(pixel_angles(target), source)).astype(np.int64)
    return np.clip(where, 0, source.n_pixels - 1)
