"""Gymnasium environments of the Butterfly robot."""

from butterfly_gym.envs.roll import ButterflyRollEnv
from butterfly_gym.envs.roll_vector import ButterflyRollVectorEnv

__all__ = ["ButterflyRollEnv", "ButterflyRollVectorEnv"]
