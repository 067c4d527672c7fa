"""Gymnasium environments over the simulated platform.

``linescan/KheperaSot-v1`` (:class:`~linescan.env.kheperasot.KheperaSotEnv`) is registered on
``import linescan``; ``gymnasium.make_vec("linescan/KheperaSot-v1", num_envs=n,
vectorization_mode="vector_entry_point")`` gives the batched
:class:`~linescan.env.vector.KheperaSotVectorEnv`.
"""

from linescan.env.config import EnvSpec, RewardSpec
from linescan.env.kheperasot import ENV_ID, KheperaSotEnv
from linescan.env.vector import KheperaSotVectorEnv

__all__ = ["ENV_ID", "EnvSpec", "KheperaSotEnv", "KheperaSotVectorEnv", "RewardSpec"]
