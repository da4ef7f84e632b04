"""butterfly-gym: event-driven physics of the Butterfly robot, a ball rolling on figure-eight plates.

The physics is the Rust crate ``butterfly-core``; this package exposes it as
:class:`Simulator`, with :class:`Params` and the plate outlines in :mod:`butterfly_gym.plates`.
"""

from butterfly_gym import plates
from butterfly_gym._native import Params, Plate, SimulationError, Simulator

__all__ = ["Params", "Plate", "SimulationError", "Simulator", "plates"]
__version__ = "0.1.0"
