"""linescan: object recognition from a one-dimensional camera in robot football.

The package follows the flow of data: :mod:`linescan.world` (the simulated KheperaSot field and
the K213 camera) → :mod:`linescan.data` (labelled data sets and their files) →
:mod:`linescan.perception` (the recognisers) → :mod:`linescan.evaluation` (metrics and the
paper's Table 2); the closed loop adds :mod:`linescan.platform` (the robot interface and the
simulated robot) and :mod:`linescan.env` (the Gymnasium environment ``linescan/KheperaSot-v0``,
registered here by name only: the environment's modules load when it is made).
"""

from linescan.errors import DataFileError, InputError, LinescanError, NotFittedError
from linescan.labels import LETTERS, DistanceClass, Label, Third

__version__ = "0.1.0"

#: The layers of the package, lowest first: a module imports only from its own layer and the
#: ones before it (``tests/test_layers.py`` checks every import). Each entry names the top-level
#: modules and packages of one layer.
LAYERS: tuple[tuple[str, ...], ...] = (
    (
        "errors",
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
    """Register ``linescan/KheperaSot-v0`` with Gymnasium by entry-point strings (cheap)."""
    from gymnasium.envs.registration import register, registry

    if "linescan/KheperaSot-v0" not in registry:
        register(
            id="linescan/KheperaSot-v0",
            entry_point="linescan.env.kheperasot:KheperaSotEnv",
            vector_entry_point="linescan.env.vector:KheperaSotVectorEnv",
        )


_register_environments()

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
