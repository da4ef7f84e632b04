"""Env steps per second through each RL library's own env interface, side by side with the
native vector env, 16 envs each: what a user of that library gets from ``ButterflyRoll-v0``
before any learning. Each case steps constant zero actions (the libraries' own random-action
paths differ in cost) for about ``seconds`` of wall time, resetting what ends as the library
does. A library that is not installed (the ``clients`` extra) is left out.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable

import gymnasium as gym
import numpy as np

from bench.envs import rate

ID = "ButterflyRoll-v0"
#: Envs per case.
NUM_ENVS = 16


def _native(**kwargs) -> gym.vector.VectorEnv:
    return gym.make_vec(ID, num_envs=NUM_ENVS, vectorization_mode="vector_entry_point", **kwargs)


def _stepping(step: Callable[[], object]) -> Callable[[], int]:
    """A function that calls ``step`` (one step of all envs) 10 times and returns the env steps."""

    def run() -> int:
        for _ in range(10):
            step()
        return 10 * NUM_ENVS

    return run


def _zeros() -> np.ndarray:
    return np.zeros((NUM_ENVS, 1), dtype=np.float32)


def _gymnasium() -> Callable[[], int]:
    env = _native()
    env.reset(seed=0)
    return _stepping(lambda: env.step(_zeros()))


def _sync() -> Callable[[], int]:
    env = gym.vector.SyncVectorEnv([lambda: gym.make(ID) for _ in range(NUM_ENVS)])
    env.reset(seed=0)
    return _stepping(lambda: env.step(_zeros()))


def _torchrl() -> Callable[[], int]:
    import torch
    from torchrl.envs import GymWrapper

    env = GymWrapper(_native(autoreset_mode="Disabled"))
    env.set_seed(0)
    td = env.reset()
    td["action"] = torch.zeros(NUM_ENVS, 1)

    def step() -> None:
        nonlocal td
        _, td = env.step_and_maybe_reset(td)
        td["action"] = torch.zeros(NUM_ENVS, 1)

    return _stepping(step)


def _skrl() -> Callable[[], int]:
    import torch
    from skrl.envs.wrappers.torch import wrap_env

    env = wrap_env(_native(), verbose=False)
    env.reset()
    zeros = torch.zeros((NUM_ENVS, 1))
    return _stepping(lambda: env.step(zeros))


def _tianshou() -> Callable[[], int]:
    from tianshou.env import DummyVectorEnv

    env = DummyVectorEnv([lambda: gym.make(ID) for _ in range(NUM_ENVS)])
    env.seed(0)
    env.reset()

    def step() -> None:
        _, _, terminated, truncated, _ = env.step(_zeros())
        done = np.flatnonzero(terminated | truncated)
        if len(done):
            env.reset(env_id=done)

    return _stepping(step)


def _pufferlib() -> Callable[[], int]:
    import pufferlib.emulation
    import pufferlib.vector

    def make(**kwargs):
        return pufferlib.emulation.GymnasiumPufferEnv(env_creator=lambda: gym.make(ID), **kwargs)

    env = pufferlib.vector.make(make, backend=pufferlib.vector.Serial, num_envs=NUM_ENVS)
    env.reset(seed=0)
    return _stepping(lambda: env.step(_zeros()))


def _sb3() -> Callable[[], int]:
    from butterfly_gym.sb3 import ButterflyVecEnv

    env = ButterflyVecEnv(NUM_ENVS)
    env.seed(0)
    env.reset()
    return _stepping(lambda: env.step(_zeros()))


#: Each case: its label, the module it needs, and its stepping function's maker.
CASES = (
    ("Gymnasium make_vec (native batch)", "gymnasium", _gymnasium),
    ("Gymnasium SyncVectorEnv over single envs", "gymnasium", _sync),
    ("SB3 butterfly_gym.sb3.ButterflyVecEnv (native batch)", "stable_baselines3", _sb3),
    ("TorchRL GymWrapper over the native batch (DISABLED autoreset)", "torchrl", _torchrl),
    ("skrl wrap_env over the native batch", "skrl", _skrl),
    ("Tianshou DummyVectorEnv over single envs", "tianshou", _tianshou),
    ("PufferLib Serial over GymnasiumPufferEnv single envs", "pufferlib", _pufferlib),
)


def table(seconds: float) -> dict[str, float]:
    """Steps per second of each case whose library is installed, by label."""
    return {label: rate(make(), seconds) for label, module, make in CASES if importlib.util.find_spec(module)}
