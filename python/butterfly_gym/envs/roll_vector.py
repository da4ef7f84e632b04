"""Natively batched ``ButterflyRoll-v0``: one Rust batch stepped in parallel with the GIL released."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from butterfly_gym.envs.config import BatchBuffers, RollConfig, check_actions, check_count, check_seeds, check_state_option
from butterfly_gym.render import Renderer

#: Integer info columns: the mode and the event counts of the step.
INTEGER_INFOS = ("mode", "impacts", "slip_starts", "lift_offs", "frictionless_impacts")


class ButterflyRollVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`butterfly_gym.envs.ButterflyRollEnv` in one native batch.

    Same arguments as the single env, plus ``num_envs``, ``max_episode_steps`` (time limit,
    default 2000; None for none), ``autoreset_mode`` (``AutoresetMode.NEXT_STEP`` by default, or
    ``SAME_STEP``; strings "NextStep"/"SameStep" accepted) and ``num_threads`` (worker threads,
    default one per core). Sub-env ``i`` seeded with ``s_i`` gives the same trajectory, bit for
    bit, as a single env reset with ``seed=s_i``, whatever the thread count.

    ``infos`` holds per-env arrays ``mode`` (0 flight, 1 stick, 2 slip), ``gap``,
    ``contact_angle``, ``normal_force``, ``friction_force``, ``slip_velocity``, ``energy``,
    ``laps``, ``torque``, ``impacts``, ``slip_starts``, ``lift_offs``, ``frictionless_impacts``,
    ``sim_error`` (each with its ``_name`` mask); with SAME_STEP also ``final_obs`` and
    ``final_info`` for the envs that ended.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int | None = 2000,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        num_threads: int | None = None,
        render_mode: str | None = None,
        **kwargs: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs = {num_envs!r} is invalid: must be an integer >= 1")
        mode = AutoresetMode(autoreset_mode) if isinstance(autoreset_mode, str) else autoreset_mode
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode = {autoreset_mode!r} is invalid: must be NEXT_STEP or SAME_STEP")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode = {render_mode!r} is invalid: must be None or 'rgb_array'")
        self.config = RollConfig(**kwargs)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self._batch = self.config.batch(
            self.num_envs,
            max_episode_steps=check_count("max_episode_steps", max_episode_steps, 1, none=True),
            autoreset="next_step" if mode == AutoresetMode.NEXT_STEP else "same_step",
            num_threads=check_count("num_threads", num_threads, 1, none=True),
        )
        self.metadata = {**self.metadata, "autoreset_mode": mode, "render_fps": round(1.0 / self.config.control_period)}
        self.single_observation_space = self.config.observation_space()
        self.single_action_space = self.config.action_space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._buffers = BatchBuffers(self._batch, self.single_observation_space.dtype)
        self._renderer: Renderer | None = None

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        state = check_state_option(options)
        seeds = check_seeds(seed, self.num_envs)
        masked = options is not None and "reset_mask" in options
        mask = np.asarray(options["reset_mask"], dtype=bool) if masked else np.ones(self.num_envs, dtype=bool)
        if mask.shape != (self.num_envs,):
            raise ValueError(f"options['reset_mask'] must have shape ({self.num_envs},), got {mask.shape}")
        for i in np.flatnonzero(mask):
            self._buffers.reset(int(i), seeds[i], state)
        if self._renderer is not None:
            self._renderer.clear()
        return self._buffers.obs.copy(), {}

    def step(self, actions: Any):
        a = check_actions(actions, self.num_envs)
        b = self._buffers
        b.step(a)
        infos = self._infos()
        if self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP and b.reset_flags.any():
            ended = b.reset_flags.copy()
            final_obs = np.empty(self.num_envs, dtype=object)
            for i in np.flatnonzero(ended):
                final_obs[i] = b.final_obs[i].copy()
            infos["final_obs"], infos["_final_obs"] = final_obs, ended
            infos["final_info"] = {k: v for k, v in infos.items() if k in b.names or k.lstrip("_") in b.names}
            infos["_final_info"] = ended
        return b.obs.copy(), b.rewards.copy(), b.terminated.copy(), b.truncated.copy(), infos

    def _infos(self) -> dict[str, Any]:
        infos: dict[str, Any] = {}
        ones = np.ones(self.num_envs, dtype=bool)
        for j, name in enumerate(self._buffers.names):
            column = self._buffers.info[:, j]
            if name == "sim_error":
                infos[name] = column != 0.0
            else:
                infos[name] = column.astype(np.int64) if name in INTEGER_INFOS else column.copy()
            infos[f"_{name}"] = ones
        return infos

    @property
    def autoreset_mode(self) -> AutoresetMode:
        """How finished sub-envs restart (Gymnasium's ``AutoresetMode``; also in ``metadata``)."""
        return self.metadata["autoreset_mode"]

    def simulator(self, index: int):
        """A copy of sub-env ``index``'s simulator."""
        return self._batch.simulator(index)

    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode is None:
            return None
        if self._renderer is None:
            self._renderer = Renderer(trail=0)
        return tuple(self._renderer.frame(self._batch.simulator(i), 0.0) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        self._renderer = None

