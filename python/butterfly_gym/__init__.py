"""butterfly-gym: event-driven physics and Gymnasium environments of the Butterfly robot.

The physics is the Rust crate ``butterfly-core``; this package exposes it as
:class:`Simulator` (with :class:`Params` and the outlines in :mod:`butterfly_gym.plates`) and
registers the environment ``ButterflyRoll-v0`` (single and natively vectorized) on import.
``CONTACT_MODES`` names the values of the envs' ``info["mode"]`` (0 flight, 1 stick, 2 slip).
"""

from importlib.metadata import version

import gymnasium

from butterfly_gym import plates
from butterfly_gym._native import (
    COMMAND_SCALE,
    CONTACT_MODES,
    MAX_EPISODE_STEPS,
    TASK_DEFAULTS,
    Linearization,
    Params,
    Plate,
    SimulationError,
    Simulator,
)

__all__ = ["COMMAND_SCALE", "CONTACT_MODES", "MAX_EPISODE_STEPS", "TASK_DEFAULTS", "Linearization", "Params", "Plate", "SimulationError",
           "Simulator", "plates"]
__version__ = version("butterfly-gym")

if "ButterflyRoll-v0" not in gymnasium.registry:
    gymnasium.register(
        id="ButterflyRoll-v0",
        entry_point="butterfly_gym.envs:ButterflyRollEnv",
        vector_entry_point="butterfly_gym.envs:ButterflyRollVectorEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )
