"""linescan: object recognition from a one-dimensional camera in robot football.

The package follows the flow of data: :mod:`linescan.world` (the simulated KheperaSot field and
the K213 camera) → :mod:`linescan.data` (labelled data sets and their files) →
:mod:`linescan.perception` (the recognisers) → :mod:`linescan.evaluation` (metrics and the
paper's Table 2); the closed loop adds :mod:`linescan.platform` (the robot interface and the
simulated robot) and :mod:`linescan.env` (the Gymnasium environment ``linescan/KheperaSot-v1``,
registered here by name only, the moment Gymnasium is imported: the environment's modules load
when it is made).

The label names (``Label``, ``Third``, ``DistanceClass``, ``LETTERS``) load from
:mod:`linescan.labels` when first asked for, so that ``import linescan`` loads neither numba nor
Gymnasium: the command line is then listening for Ctrl-C before the half second they take.
"""

import importlib.util
import sys
from types import ModuleType
from typing import Any

from linescan.errors import DataFileError, InputError, LinescanError, NotFittedError

#: Names of :mod:`linescan.labels` this package gives, loaded when first asked for.
_LABEL_NAMES = ("LETTERS", "DistanceClass", "Label", "Third")


def __getattr__(name: str) -> Any:
    """``linescan.Label`` and the other label names, from :mod:`linescan.labels` (PEP 562)."""
    if name in _LABEL_NAMES:
        import linescan.labels

        return getattr(linescan.labels, name)
    raise AttributeError(f"module 'linescan' has no attribute {name!r}")


__version__ = "0.1.0"

#: The layers of the package, lowest first: a module imports only from its own layer and the
#: ones before it (``tests/test_layers.py`` checks every import). Each entry names the top-level
#: modules and packages of one layer.
LAYERS: tuple[tuple[str, ...], ...] = (
    (
        "errors",
        "allocator",
        "limits",
        "files",
        "jit",
        "progress",
        "paper",
        "optics",
        "cameras",
        "labels",
        "validation",
    ),
    ("representations",),
    ("world",),
    ("data",),
    ("perception",),
    ("modeling",),
    ("behaviour",),
    ("control",),
    ("platform",),
    ("play",),
    ("training",),
    ("evaluation",),
    ("figures",),
    ("env",),
    ("cli", "__main__"),
)


def layer_of(module: str) -> int | None:
    """The index in :data:`LAYERS` of a module given by its dotted name (``linescan`` itself is
    the lowest; None for a name outside every layer)."""
    parts = module.split(".")
    if parts[0] != "linescan":
        return None
    if len(parts) == 1:
        return 0
    for index, names in enumerate(LAYERS):
        if parts[1] in names:
            return index
    return None


def _register_environments() -> None:
    """Register ``linescan/KheperaSot-v1`` with Gymnasium by entry-point strings (cheap)."""
    from gymnasium.envs.registration import register, registry

    if "linescan/KheperaSot-v1" not in registry:
        register(
            id="linescan/KheperaSot-v1",
            entry_point="linescan.env.kheperasot:KheperaSotEnv",
            vector_entry_point="linescan.env.vector:KheperaSotVectorEnv",
        )


class _RegisterWhenGymnasiumLoads:
    """Registers the environment the moment Gymnasium has loaded, wherever it is imported.

    ``import linescan`` then costs neither Gymnasium nor numpy (a quarter of a second), yet
    ``gymnasium.make("linescan/KheperaSot-v1")`` works after it as before. The finder answers
    for ``gymnasium`` alone, once: it takes itself off :data:`sys.meta_path`, lets the other
    finders find Gymnasium, and runs :func:`_register_environments` after Gymnasium's package
    has been executed.
    """

    def find_spec(self, name: str, path: object = None, target: object = None) -> Any:
        if name != "gymnasium":
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        if spec is not None and spec.loader is not None:
            load = spec.loader.exec_module

            def exec_module(module: ModuleType) -> None:
                load(module)
                _register_environments()

            spec.loader.exec_module = exec_module  # type: ignore[method-assign]
        return spec


if "gymnasium" in sys.modules:
    _register_environments()
elif importlib.util.find_spec("gymnasium") is not None:
    sys.meta_path.insert(0, _RegisterWhenGymnasiumLoads())

__all__ = [
    "LAYERS",
    "LETTERS",
    "DataFileError",
    "DistanceClass",
    "InputError",
    "Label",
    "LinescanError",
    "NotFittedError",
    "Third",
    "__version__",
    "layer_of",
]
