"""SB3 PPO end to end on ``ButterflyVecEnv`` against a zero-cost VecEnv with the same spaces.

Both train the default configuration's PPO (train/configs/ppo_default.yaml: 16 envs, n_steps
256, batch 1024, 10 epochs, a 64-64 MLP, observation and reward normalization) for the same
number of steps on the CPU; the ratio of their steps per second shows how much of training
time the environment takes.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

#: Envs, rollout length and optimisation settings of the default training configuration.
NUM_ENVS = 16
PPO_SETTINGS: dict[str, Any] = {
    "n_steps": 256,
    "batch_size": 1024,
    "n_epochs": 10,
    "learning_rate": 3e-4,
    "gamma": 0.999,
    "gae_lambda": 0.95,
    "policy_kwargs": {"net_arch": [64, 64], "log_std_init": -1.0},
}


def zero_cost_env(num_envs: int):
    """A VecEnv with ButterflyRoll-v0's spaces whose step costs nothing: zeros, never done."""
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv

    from butterfly_gym.envs.config import RollConfig

    config = RollConfig()

    class ZeroCostVecEnv(VecEnv):
        def __init__(self) -> None:
            super().__init__(num_envs, config.observation_space(), config.action_space())
            self._obs = np.zeros((num_envs, *self.observation_space.shape), dtype=np.float32)
            self._rewards = np.zeros(num_envs, dtype=np.float32)
            self._dones = np.zeros(num_envs, dtype=bool)

        def reset(self):
            return self._obs.copy()

        def step_async(self, actions):
            """The actions change nothing."""

        def step_wait(self):
            return self._obs.copy(), self._rewards.copy(), self._dones.copy(), [{} for _ in range(num_envs)]

        def close(self):
            """Nothing to release."""

        def get_attr(self, attr_name, indices=None):
            return [None] * num_envs

        def set_attr(self, attr_name, value, indices=None):
            """The sub-envs have no attributes to set."""

        def env_method(self, method_name, *args, indices=None, **kwargs):
            return [None] * num_envs

        def env_is_wrapped(self, wrapper_class, indices=None):
            return [False] * num_envs

    return ZeroCostVecEnv()


def steps_per_second(env, total_steps: int) -> float:
    """PPO's steps per second learning ``total_steps`` on ``env`` (normalized as in training)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    env = VecNormalize(VecMonitor(env), gamma=PPO_SETTINGS["gamma"])
    model = PPO("MlpPolicy", env, seed=0, device="cpu", verbose=0, **PPO_SETTINGS)
    start = time.perf_counter()
    model.learn(total_timesteps=total_steps)
    return total_steps / (time.perf_counter() - start)


def table(rollouts: int = 4, repeats: int = 2) -> dict[str, float]:
    """Steps per second of PPO on our env (the training configuration's ``reset_rate=2``) and on
    the zero-cost env: ``rollouts`` rollouts each, best of ``repeats`` alternating runs, after a
    warm-up run that pays the lazy imports of torch and SB3."""
    from butterfly_gym.sb3 import ButterflyVecEnv

    total = rollouts * NUM_ENVS * PPO_SETTINGS["n_steps"]
    steps_per_second(zero_cost_env(NUM_ENVS), NUM_ENVS * PPO_SETTINGS["n_steps"])
    best = {"ButterflyVecEnv": 0.0, "zero-cost VecEnv": 0.0}
    for _ in range(repeats):
        ours = steps_per_second(ButterflyVecEnv(NUM_ENVS, reset_rate=2.0), total)
        zero = steps_per_second(zero_cost_env(NUM_ENVS), total)
        best = {"ButterflyVecEnv": max(best["ButterflyVecEnv"], ours), "zero-cost VecEnv": max(best["zero-cost VecEnv"], zero)}
    return best
