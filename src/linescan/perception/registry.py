"""Recognisers by name: the names used on the command line and in results."""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

from linescan import paper
from linescan.errors import DataFileError, InputError
from linescan.files import read_json
from linescan.perception.base import FORMAT, READABLE_FORMATS, Recogniser

__all__ = [
    "ALIASES",
    "BEST_METHOD",
    "DEFAULT_METHOD",
    "METHOD_NAMES",
    "PAPER_METHODS",
    "RECOGNISERS",
    "load_recogniser",
    "make_recogniser",
    "resolve_method",
]

#: name -> (module, class, constructor keywords). Imported lazily so that one broken or slow
#: module does not weigh on the others.
RECOGNISERS: dict[str, tuple[str, str, dict[str, Any]]] = {
    "threshold": ("linescan.perception.threshold", "ThresholdRecogniser", {}),
    "threshold-std": ("linescan.perception.threshold", "ThresholdStdRecogniser", {}),
    "neural": ("linescan.perception.neural", "NeuralRecogniser", {}),
    "fuzzy-v1": ("linescan.perception.fuzzy", "FuzzyRecogniser", {"version": 1}),
    "fuzzy-v2": ("linescan.perception.fuzzy", "FuzzyRecogniser", {"version": 2}),
    "fuzzy-v3": ("linescan.perception.fuzzy", "FuzzyRecogniser", {"version": 3}),
    "fuzzy-v1-argmax": (
        "linescan.perception.fuzzy",
        "FuzzyRecogniser",
        {"version": 1, "defuzzify": "argmax"},
    ),
    "fuzzy-v2-argmax": (
        "linescan.perception.fuzzy",
        "FuzzyRecogniser",
        {"version": 2, "defuzzify": "argmax"},
    ),
    "fuzzy-v3-argmax": (
        "linescan.perception.fuzzy",
        "FuzzyRecogniser",
        {"version": 3, "defuzzify": "argmax"},
    ),
    "neuro-fuzzy": ("linescan.perception.neurofuzzy", "NeuroFuzzyRecogniser", {}),
    "pixelnet": ("linescan.perception.pixelnet", "PixelNetRecogniser", {}),
    "pixelnet-sim": ("linescan.perception.pixelnet", "ShippedPixelNet", {}),
    "pixelnet-motion": ("linescan.perception.pixelnet", "ShippedMotionPixelNet", {}),
}

#: The method the documentation recommends; ``best`` names it wherever a method is taken.
BEST_METHOD = "pixelnet-sim"

#: Other names of methods: alias -> name in :data:`RECOGNISERS`.
ALIASES: dict[str, str] = {"best": BEST_METHOD}

#: Every name a method may be given by (the registered names, then the aliases).
METHOD_NAMES: tuple[str, ...] = (*RECOGNISERS, *ALIASES)

#: The recogniser used when none is named: the recommended one, which needs no fitting.
DEFAULT_METHOD = BEST_METHOD

#: The paper's six columns of Table 2, in its order (:data:`linescan.paper.PAPER_METHODS`).
PAPER_METHODS = paper.PAPER_METHODS


def resolve_method(name: str) -> str:
    """The registered name of a method given by name or alias (``best``).

    Raises
    ------
    InputError
        On a name that is neither.
    """
    name = ALIASES.get(name, name)
    if name not in RECOGNISERS:
        known = ", ".join(METHOD_NAMES)
        raise InputError(f"unknown method {name!r}; known methods: {known}")
    return name


def _class_of(name: str) -> tuple[type[Recogniser], dict[str, Any]]:
    name = resolve_method(name)
    module, cls_name, defaults = RECOGNISERS[name]
    return getattr(importlib.import_module(module), cls_name), dict(defaults)


def make_recogniser(name: str, **params: Any) -> Recogniser:
    """A new recogniser by its name, with the paper's defaults unless ``params`` override.

    Parameters
    ----------
    name : str
        One of :data:`RECOGNISERS` or an alias of :data:`ALIASES` (``best``).
    **params
        Hyper-parameters to override.

    Raises
    ------
    InputError
        On an unknown name or parameter.
    """
    cls, defaults = _class_of(name)
    defaults.update(params)
    try:
        return cls(**defaults)
    except TypeError as exc:
        raise InputError(f"{name}: {exc}") from None


def load_recogniser(path: str | Path) -> Recogniser:
    """Load a recogniser saved with :meth:`Recogniser.save` (JSON; no code is run).

    A file larger than ``LIMITS.max_model_bytes`` (:mod:`linescan.limits`) is refused from its
    size, before it is parsed.

    Raises
    ------
    DataFileError
        When the file cannot be read, is too large, is not JSON, or does not describe a known
        recogniser.
    """
    data = read_json(path, limit="max_model_bytes")
    if not isinstance(data, dict) or data.get("format") not in READABLE_FORMATS:
        raise DataFileError(path, f"is not a linescan recogniser (no format {FORMAT!r})")
    method = data.get("method")
    if method not in RECOGNISERS:
        raise DataFileError(path, f"names unknown method {method!r}")
    cls, _ = _class_of(method)
    return cls.from_dict(data, source=str(path))
