"""A Stable-Baselines3 ``VecEnv`` over the native batch of ``ButterflyRoll-v0``.

``ButterflyVecEnv(num_envs, **env_kwargs)`` behaves like ``DummyVecEnv`` over ``num_envs`` single
envs made with the same arguments and wrapped in a ``TimeLimit`` of ``max_episode_steps`` (the
same seeds give the same trajectories bit for bit), but steps all of them in Rust in parallel.
Finished episodes reset in the same step; their last observation is in
``infos[i]["terminal_observation"]`` and ``infos[i]["TimeLimit.truncated"]`` tells a time-out
from a drop, which PPO needs to bootstrap.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvWrapper

from butterfly_gym.envs.config import BatchBuffers, RollConfig, check_actions
from butterfly_gym.render import Renderer


class ButterflyVecEnv(VecEnv):
    """``num_envs`` rolling-task envs in one native batch (see the module docstring)."""

    def __init__(self, num_envs: int = 8, max_episode_steps: int | None = 2000, num_threads: int | None = None,
                 render_mode: str | None = None, **kwargs: Any) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs = {num_envs!r} is invalid: must be an integer >= 1")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode = {render_mode!r} is invalid: must be None or 'rgb_array'")
        self.config = RollConfig(**kwargs)
        self._batch = self.config.batch(int(num_envs), max_episode_steps=max_episode_steps, autoreset="same_step",
                                        num_threads=num_threads)
        self.render_mode = render_mode
        super().__init__(int(num_envs), self.config.observation_space(), self.config.action_space())
        self._buffers = BatchBuffers(self._batch, self.observation_space.dtype)
        self._actions = np.zeros(self.num_envs)
        self._renderer: Renderer | None = None

    def reset(self) -> np.ndarray:
        for i in range(self.num_envs):
            self._buffers.reset(i, self._seeds[i], None)
        self._reset_seeds()
        self._reset_options()
        return self._buffers.obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = check_actions(actions, self.num_envs)

    def step_wait(self):
        b = self._buffers
        b.step(self._actions)
        dones = b.terminated | b.truncated
        names = b.names
        infos: list[dict[str, Any]] = [dict(zip(names, row)) for row in b.info.tolist()]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = b.final_obs[i].copy()
            infos[i]["TimeLimit.truncated"] = bool(b.truncated[i] and not b.terminated[i])
        return b.obs.copy(), b.rewards.astype(np.float32), dones, infos

    def set_robot_scale(self, scale: float) -> None:
        """Width in [0, 1] of the robot distribution for episodes that start from now on (see
        ``butterfly_gym.randomization``); a curriculum calls it during training."""
        self._batch.set_robot_scale(float(scale))

    @property
    def robot_scale(self) -> float | None:
        """Width of the robot distribution (None without it)."""
        return self._batch.robot_scale()

    def close(self) -> None:
        self._renderer = None

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            return [None] * self.num_envs
        if self._renderer is None:
            self._renderer = Renderer(trail=0)
        return [self._renderer.frame(self._batch.simulator(i), float(self._actions[i])) for i in range(self.num_envs)]

    def _indices(self, indices: VecEnvIndices) -> list[int]:
        return list(self._get_indices(indices))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        values = {"config": self.config, "render_mode": self.render_mode}
        if attr_name not in values:
            raise AttributeError(f"ButterflyVecEnv sub-envs have no attribute {attr_name!r}; available: {sorted(values)}")
        return [values[attr_name] for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError("ButterflyVecEnv sub-envs are native; their settings are fixed at construction")

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any) -> list[Any]:
        if method_name != "simulator":
            raise AttributeError(f"ButterflyVecEnv sub-envs have no method {method_name!r}; available: simulator")
        return [self._batch.simulator(i) for i in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]


class VecActionHistory(VecEnvWrapper):
    """Appends the last ``length`` actions (oldest first, zeros before an episode's first step)
    to every observation: under a sensing delay of ``d`` steps the policy observes a state from
    before its last ``d`` actions, and this tells it what they were. Terminal observations in
    ``infos`` get the finished episode's actions."""

    def __init__(self, venv: VecEnv, length: int) -> None:
        if isinstance(length, bool) or not isinstance(length, (int, np.integer)) or length < 1:
            raise ValueError(f"length = {length!r} is invalid: must be an integer >= 1")
        box = venv.observation_space
        low = np.concatenate([box.low, np.full(length, -1.0, box.dtype)])
        high = np.concatenate([box.high, np.full(length, 1.0, box.dtype)])
        super().__init__(venv, observation_space=spaces.Box(low, high, dtype=box.dtype))
        self.length = int(length)
        self.history = np.zeros((venv.num_envs, self.length), dtype=box.dtype)

    def _with_history(self, obs: np.ndarray) -> np.ndarray:
        return np.concatenate([obs, self.history], axis=1)

    def reset(self) -> np.ndarray:
        self.history[:] = 0.0
        return self._with_history(self.venv.reset())

    def step_async(self, actions: np.ndarray) -> None:
        self.history = np.roll(self.history, -1, axis=1)
        self.history[:, -1] = np.clip(np.asarray(actions, dtype=np.float64).reshape(self.num_envs), -1.0, 1.0)
        self.venv.step_async(actions)

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for i in np.flatnonzero(dones):
            if "terminal_observation" in infos[i]:
                infos[i]["terminal_observation"] = np.concatenate([infos[i]["terminal_observation"], self.history[i]])
            self.history[i] = 0.0
        return self._with_history(obs), rewards, dones, infos
