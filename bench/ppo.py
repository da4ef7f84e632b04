"""SB3 PPO end to end on ``ButterflyVecEnv`` against a zero-cost VecEnv with the same spaces.

Both train with the settings of the default training configuration, read from
``train/configs/ppo_default.yaml`` of the source checkout (its envs, PPO settings and env
arguments, SB3's ``MlpPolicy``, observation and reward normalization, torch's thread count; the
learning rate held at its start), for the same number of steps on the CPU; the ratio of their
steps per second shows how much of training time the environment takes.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from bench.train import TRAINERS

#: The training configuration of a source checkout, whose settings the benchmark trains with.
DEFAULT_CONFIG = TRAINERS["sb3"]


def training_settings(path: Path = DEFAULT_CONFIG) -> tuple[int, dict[str, Any], float, dict[str, Any], int | None]:
    """Number of envs, PPO keyword arguments, reward-normalization gamma, env arguments and
    torch thread count (None: torch's default) of the training configuration at ``path``."""
    import yaml

    if not path.exists():
        raise FileNotFoundError(f"the PPO benchmark reads the training configuration {path}: run it from a source checkout")
    config = yaml.safe_load(path.read_text())
    ppo = {k: v for k, v in config["ppo"].items() if k not in ("policy", "anneal_lr")}
    ppo["learning_rate"] = float(ppo["learning_rate"])
    env = config["env"]
    return int(env["num_envs"]), ppo, float(config["normalize"]["gamma"]), dict(env.get("kwargs", {})), config.get("torch_threads")


@contextmanager
def torch_threads(count: int | None) -> Iterator[None]:
    """Torch on ``count`` threads (None: as it is) inside the block, restored afterwards."""
    import torch

    previous = torch.get_num_threads()
    if count is not None:
        torch.set_num_threads(count)
    try:
        yield
    finally:
        torch.set_num_threads(previous)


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


def busy_env(num_envs: int, work: Callable[[], object]):
    """The zero-cost VecEnv doing ``work`` in each ``step_wait``: what an env's own cost does to
    the rest of training, apart from its time."""
    env = zero_cost_env(num_envs)
    step_wait = env.step_wait

    def working_step_wait():
        work()
        return step_wait()

    env.step_wait = working_step_wait
    return env


def spin(microseconds: float) -> Callable[[], None]:
    """Work that takes ``microseconds`` and touches no memory."""
    def work() -> None:
        start = time.perf_counter()
        while time.perf_counter() - start < 1e-6 * microseconds:
            pass
    return work


def sweep_memory(kilobytes: int) -> Callable[[], object]:
    """Work that reads and writes ``kilobytes`` of memory (a sort of that many random floats)."""
    values = np.random.default_rng(0).normal(size=kilobytes * 1024 // 8)
    return lambda: np.sort(values)


def time_split(env, total_steps: int, ppo: dict[str, Any], gamma: float) -> dict[str, float]:
    """Microseconds per vector step of PPO learning ``total_steps`` on ``env`` (normalized as in
    training): in all, in the env's ``step_wait``, in the monitor and normalization wrappers
    around it, in the policy's forward passes while collecting rollouts, and in SB3's ``train``."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    spent = {"step_wait": 0.0, "wrappers": 0.0, "forward": 0.0, "train": 0.0}

    def timed(function: Callable, part: str) -> Callable:
        def run(*args, **kwargs):
            start = time.perf_counter()
            result = function(*args, **kwargs)
            spent[part] += time.perf_counter() - start
            return result
        return run

    env.step_wait = timed(env.step_wait, "step_wait")
    wrapped = VecNormalize(VecMonitor(env), gamma=gamma)
    wrapped.step_wait = timed(wrapped.step_wait, "wrappers")
    model = PPO("MlpPolicy", wrapped, seed=0, device="cpu", verbose=0, **ppo)
    model.policy.forward = timed(model.policy.forward, "forward")
    model.train = timed(model.train, "train")
    start = time.perf_counter()
    model.learn(total_timesteps=total_steps)
    total = time.perf_counter() - start
    spent["wrappers"] -= spent["step_wait"]
    vector_steps = model.num_timesteps / env.num_envs
    return {"total": 1e6 * total / vector_steps, **{part: 1e6 * t / vector_steps for part, t in spent.items()}}


def profile(rollouts: int = 4, config: Path = DEFAULT_CONFIG) -> dict[str, dict[str, float]]:
    """:func:`time_split` of ``rollouts`` rollouts on our env (with and without the training's
    env arguments), the zero-cost env, and the zero-cost env spinning 80 us or sorting 320 KB in
    each step, with the training configuration's settings."""
    from butterfly_gym.sb3 import ButterflyVecEnv

    num_envs, ppo, gamma, kwargs, threads = training_settings(config)
    cases = {
        "ButterflyVecEnv": lambda: ButterflyVecEnv(num_envs, **kwargs),
        "ButterflyVecEnv, nominal robot": lambda: ButterflyVecEnv(num_envs),
        "zero-cost VecEnv": lambda: zero_cost_env(num_envs),
        "zero-cost, spinning 80 us": lambda: busy_env(num_envs, spin(80.0)),
        "zero-cost, sorting 320 KB": lambda: busy_env(num_envs, sweep_memory(320)),
    }
    with torch_threads(threads):
        time_split(zero_cost_env(num_envs), num_envs * ppo["n_steps"], ppo, gamma)
        return {name: time_split(make(), rollouts * num_envs * ppo["n_steps"], ppo, gamma) for name, make in cases.items()}


def steps_per_second(env, total_steps: int, ppo: dict[str, Any], gamma: float) -> float:
    """PPO's steps per second learning ``total_steps`` on ``env`` (normalized as in training)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    env = VecNormalize(VecMonitor(env), gamma=gamma)
    model = PPO("MlpPolicy", env, seed=0, device="cpu", verbose=0, **ppo)
    start = time.perf_counter()
    model.learn(total_timesteps=total_steps)
    return total_steps / (time.perf_counter() - start)


def table(rollouts: int = 4, repeats: int = 5, config: Path = DEFAULT_CONFIG) -> dict[str, float]:
    """Steps per second of PPO on our env (with the training configuration's env arguments) and
    on the zero-cost env: ``rollouts`` rollouts each, best of ``repeats`` alternating runs (single
    runs vary by 10-20% on a shared machine), after a warm-up run that pays the lazy imports of
    torch and SB3; torch runs on the configuration's thread count, as in training, and is
    restored afterwards."""
    from butterfly_gym.sb3 import ButterflyVecEnv

    num_envs, ppo, gamma, kwargs, threads = training_settings(config)
    with torch_threads(threads):
        rollout = num_envs * ppo["n_steps"]
        steps_per_second(zero_cost_env(num_envs), rollout, ppo, gamma)
        best = {"ButterflyVecEnv": 0.0, "zero-cost VecEnv": 0.0}
        for _ in range(repeats):
            ours = steps_per_second(ButterflyVecEnv(num_envs, **kwargs), rollouts * rollout, ppo, gamma)
            zero = steps_per_second(zero_cost_env(num_envs), rollouts * rollout, ppo, gamma)
            best = {"ButterflyVecEnv": max(best["ButterflyVecEnv"], ours),
                    "zero-cost VecEnv": max(best["zero-cost VecEnv"], zero)}
    return best


if __name__ == "__main__":
    print("| env (16 envs, default PPO config) | us per vector step | step_wait | wrappers | forward | train |")
    print("|---|---|---|---|---|---|")
    for name, t in profile().items():
        print(f"| {name} | {t['total']:.0f} | {t['step_wait']:.0f} | {t['wrappers']:.0f} | {t['forward']:.0f} | {t['train']:.0f} |")
