"""Natively batched ``ButterflyRoll-v0``: one Rust batch stepped in parallel with the GIL released."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from butterfly_gym import MAX_EPISODE_STEPS, checks
from butterfly_gym.envs.config import BatchBuffers, RollConfig, check_actions, check_count, check_seeds, check_state_option
from butterfly_gym.render import Renderer

#: How the native batch names Gymnasium's autoreset modes.
AUTORESET_NAMES = {AutoresetMode.NEXT_STEP: "next_step", AutoresetMode.SAME_STEP: "same_step", AutoresetMode.DISABLED: "disabled"}
#: The settings ``set_attr`` changes (the same value for every sub-env: the batch shares them).
SETTABLE = ("target_speed", "robot_scale")


class ButterflyRollVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`butterfly_gym.envs.ButterflyRollEnv` in one native batch.

    Same arguments as the single env, plus ``num_envs``, ``max_episode_steps`` (time limit,
    default 2000; None for none), ``autoreset_mode`` (``AutoresetMode.NEXT_STEP`` by default,
    ``SAME_STEP`` or ``DISABLED``; strings "NextStep"/"SameStep"/"Disabled" accepted) and
    ``num_threads`` (worker threads, default one per core). Sub-env ``i`` seeded with ``s_i``
    gives the same trajectory, bit for bit, as a single env reset with ``seed=s_i``, whatever the
    thread count.

    ``infos`` of ``reset`` and ``step`` hold the single env's info keys as per-env arrays, each
    with its ``_name`` mask (the envs the call reset or stepped): ``mode`` (index into
    ``butterfly_gym.CONTACT_MODES``), ``gap``, ``contact_angle``, ``normal_force``,
    ``friction_force``, ``slip_velocity``, ``energy``, ``laps``, ``torque``, ``command``, ``impacts``,
    ``slip_starts``, ``lift_offs``, ``frictionless_impacts``, ``sim_error``, and ``q``, ``qd``
    of shape ``(num_envs, 4)``; with SAME_STEP also ``final_obs`` and ``final_info`` for the
    envs that ended. With DISABLED, envs that ended are restarted by
    ``reset(options={"reset_mask": mask})``, and stepping one before that raises
    ``gymnasium.error.ResetNeeded``, as does stepping before the first ``reset``.

    ``call(name)`` and ``get_attr(name)`` give a tuple with one value per sub-env: the methods
    ``render``, ``simulator``, ``sensors``, ``episode_max_torque``, and the settings
    (``control_period``, ``observation_mode``, ...; ``render_mode``, ``metadata``, ``spec``,
    ``observation_space`` and ``action_space`` of one env). ``set_attr`` sets ``target_speed``
    or ``robot_scale`` (a curriculum), one value for all.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int | None = MAX_EPISODE_STEPS,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        num_threads: int | None = None,
        render_mode: str | None = None,
        **kwargs: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs = {num_envs!r} is invalid: must be an integer >= 1")
        mode = autoreset_mode_of(autoreset_mode)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode = {render_mode!r} is invalid: must be None or 'rgb_array'")
        self.config = RollConfig(**kwargs)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self._batch = self.config.batch(
            self.num_envs,
            max_episode_steps=check_count("max_episode_steps", max_episode_steps, 1, none=True),
            autoreset=AUTORESET_NAMES[mode],
            num_threads=check_count("num_threads", num_threads, 1, none=True),
        )
        self.metadata = {**self.metadata, "autoreset_mode": mode, "render_fps": round(1.0 / self.config.control_period)}
        self.single_observation_space = self.config.observation_space()
        self.single_action_space = self.config.action_space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._buffers = BatchBuffers(self._batch, self.single_observation_space.dtype)
        self._renderer: Renderer | None = None
        # envs that need a reset before they step: all until the first reset; with DISABLED
        # also those whose episode ended
        self._needs_reset = np.ones(self.num_envs, dtype=bool)

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        state = check_state_option(options)
        seeds = check_seeds(seed, self.num_envs)
        mask = reset_mask_of(options, self.num_envs)
        for i in np.flatnonzero(mask):
            self._buffers.reset(int(i), seeds[i], state)
        self._needs_reset[mask] = False
        if self._renderer is not None:
            self._renderer.clear()
        return self._buffers.obs.copy(), self._infos(mask)

    def step(self, actions: Any):
        if self._needs_reset.any():
            waiting = np.flatnonzero(self._needs_reset).tolist()
            raise ResetNeeded(f"sub-envs {waiting} need a reset before step(): call reset() first"
                              + (", with options={'reset_mask': mask} for those whose episode ended"
                                 if self.autoreset_mode == AutoresetMode.DISABLED else ""))
        a = check_actions(actions, self.num_envs)
        b = self._buffers
        b.step(a)
        columns = b.infos()
        everyone = np.ones(self.num_envs, dtype=bool)
        if self.autoreset_mode == AutoresetMode.DISABLED:
            self._needs_reset |= b.terminated | b.truncated
        if self.autoreset_mode != AutoresetMode.SAME_STEP or not b.reset_flags.any():
            return b.obs.copy(), b.rewards.copy(), b.terminated.copy(), b.truncated.copy(), with_masks(columns, everyone)
        # as Gymnasium's vector envs: an env that reset in this step reports its new episode's
        # start; its last step's info and observation go to final_info and final_obs
        ended = b.reset_flags.copy()
        final_info = with_masks({k: v.copy() for k, v in columns.items()}, ended)
        final_obs = np.empty(self.num_envs, dtype=object)
        for i in np.flatnonzero(ended):
            final_obs[i] = b.final_obs[i].copy()
            start = self._batch.info(int(i))
            for name, column in columns.items():
                column[i] = start[name]
        infos = with_masks(columns, everyone)
        infos["final_obs"], infos["_final_obs"] = final_obs, ended
        infos["final_info"], infos["_final_info"] = final_info, ended
        return b.obs.copy(), b.rewards.copy(), b.terminated.copy(), b.truncated.copy(), infos

    def _infos(self, mask: np.ndarray) -> dict[str, Any]:
        return with_masks(self._buffers.infos(), mask)

    @property
    def autoreset_mode(self) -> AutoresetMode:
        """How finished sub-envs restart (Gymnasium's ``AutoresetMode``; also in ``metadata``)."""
        return self.metadata["autoreset_mode"]

    def simulator(self, index: int):
        """A copy of sub-env ``index``'s simulator."""
        return self._batch.simulator(index)

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """One result per sub-env of its method ``name`` (called with ``args``, ``kwargs``) or
        its attribute ``name`` (see the class docstring for which there are)."""
        n = self.num_envs
        if name == "render":
            frames = self.render()
            return frames if frames is not None else (None,) * n
        per_env = {"simulator": self._batch.simulator, "sensors": self._batch.sensors,
                   "episode_max_torque": self._batch.max_torque}
        if name in per_env:
            return tuple(per_env[name](i) for i in range(n))
        single = {"render_mode": self.render_mode, "metadata": self.metadata, "spec": self.spec,
                  "observation_space": self.single_observation_space, "action_space": self.single_action_space,
                  "robot_scale": self._batch.robot_scale()}
        settings = {f.name for f in dataclasses.fields(RollConfig)}
        if name in single:
            return (single[name],) * n
        if name in settings:
            return (getattr(self.config, name),) * n
        available = sorted(["render", *per_env, *single, *settings])
        raise AttributeError(f"the sub-envs of ButterflyRollVectorEnv have no attribute {name!r}; available: {available}")

    def get_attr(self, name: str) -> tuple[Any, ...]:
        """One value per sub-env of the attribute ``name`` (as :meth:`call`)."""
        return self.call(name)

    def set_attr(self, name: str, values: Any) -> None:
        """Sets ``target_speed`` [rad/s, or None] or ``robot_scale`` (in [0, 1]) of every sub-env
        from the next step (``target_speed``) or episode (``robot_scale``) on: one value, or a
        list or tuple of ``num_envs`` equal values (the batch shares its settings)."""
        if name not in SETTABLE:
            raise AttributeError(f"set_attr({name!r}): the settable attributes are {list(SETTABLE)}; "
                                 "other settings are fixed when the env is made")
        if isinstance(values, (list, tuple)):
            if len(values) != self.num_envs:
                raise ValueError(f"set_attr({name!r}, values): values must be one value or {self.num_envs}, got {len(values)}")
            if any(v != values[0] for v in values):
                raise ValueError(f"set_attr({name!r}, values): the sub-envs share {name}, so the values must be equal")
            values = values[0]
        if name == "robot_scale":
            self._batch.set_robot_scale(checks.real("robot_scale", values, 0.0, 1.0))
            return
        config = dataclasses.replace(self.config, target_speed=values)
        self._batch.set_target_speed(None if values is None else float(values))
        self.config = config

    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode is None:
            return None
        if self._renderer is None:
            self._renderer = Renderer(trail=0)
        return tuple(self._renderer.frame(self._batch.simulator(i), 0.0) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        self._renderer = None


def with_masks(columns: dict[str, np.ndarray], mask: np.ndarray) -> dict[str, Any]:
    """Gymnasium's vector info: each column beside its ``_name`` mask."""
    infos: dict[str, Any] = {}
    for name, column in columns.items():
        infos[name], infos[f"_{name}"] = column, mask.copy()
    return infos


def autoreset_mode_of(value: Any) -> AutoresetMode:
    """Gymnasium's ``AutoresetMode`` from itself or its value ("NextStep", "SameStep",
    "Disabled"); a ``ValueError`` naming ``autoreset_mode`` otherwise."""
    try:
        return AutoresetMode(value)
    except ValueError:
        raise ValueError(f"autoreset_mode = {value!r} is invalid: must be an AutoresetMode or one of "
                         f"{[m.value for m in AutoresetMode]}") from None


def reset_mask_of(options: dict[str, Any] | None, count: int) -> np.ndarray:
    """The envs a vector reset restarts: ``options["reset_mask"]`` (a bool array of ``count``
    with at least one True), or all."""
    if options is None or "reset_mask" not in options:
        return np.ones(count, dtype=bool)
    mask = options["reset_mask"]
    if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_:
        raise TypeError(f"options['reset_mask'] must be a numpy bool array of shape ({count},), got {mask!r}")
    if mask.shape != (count,):
        raise ValueError(f"options['reset_mask'] must have shape ({count},), got {mask.shape}")
    if not mask.any():
        raise ValueError("options['reset_mask'] must have at least one True entry")
    return mask.copy()
