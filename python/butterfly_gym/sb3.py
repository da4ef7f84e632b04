"""A Stable-Baselines3 ``VecEnv`` over the native batch of ``ButterflyRoll-v0``.

``ButterflyVecEnv(num_envs, **env_kwargs)`` behaves like ``DummyVecEnv`` over ``num_envs`` single
envs made with the same arguments and wrapped in a ``TimeLimit`` of ``max_episode_steps`` (the
same seeds give the same trajectories bit for bit), but steps all of them in Rust in parallel.
Finished episodes reset in the same step; their last observation is in
``infos[i]["terminal_observation"]``, and ``infos[i]["TimeLimit.truncated"]`` tells a time-out
from a drop, which PPO needs to bootstrap. Each info has the single env's keys and types besides.
"""

from __future__ import annotations

import dataclasses
from abc import abstractmethod
from collections.abc import MutableMapping, Sequence
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, create_mlp
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvWrapper
from torch import nn

from butterfly_gym import MAX_EPISODE_STEPS, mirror
from butterfly_gym.envs.config import BatchBuffers, RollConfig, check_actions, check_count
from butterfly_gym.render import Renderer

#: What :class:`VecPhysics` appends to observations, with units: the quantities the robot
#: distribution draws per episode (the plate's outline aside).
PHYSICS_NAMES = ("frame_inertia [g m^2]", "friction_static", "friction_kinetic", "restitution", "frame_coulomb [mN m]",
                 "ball_mass [g]", "max_torque [mN m]", "latency [steps]", "observation_noise [scale]")


class StepInfo(MutableMapping):
    """One env's info of one step, read from that step's per-env info arrays (``columns``, keyed
    as the single env's info) when a key is read: a dict's behaviour (``copy`` gives a plain
    dict) without building one per env and step, which costs as much as the physics. Keys set
    on it (``terminal_observation``, a wrapper's) are its own."""

    __slots__ = ("_columns", "_index", "_own")

    def __init__(self, columns: dict[str, np.ndarray], index: int) -> None:
        self._columns, self._index = columns, index
        self._own: dict[str, Any] | None = None

    def __getitem__(self, key: str) -> Any:
        own = self._own
        if own is not None and key in own:
            value = own[key]
            if value is _DELETED:
                raise KeyError(key)
            return value
        return self._columns[key][self._index]

    def __setitem__(self, key: str, value: Any) -> None:
        if self._own is None:
            self._own = {}
        self._own[key] = value

    def __delitem__(self, key: str) -> None:
        if key not in self:
            raise KeyError(key)
        self[key] = _DELETED

    def __iter__(self):
        own = self._own or {}
        yield from (k for k in self._columns if own.get(k) is not _DELETED)
        yield from (k for k, v in own.items() if k not in self._columns and v is not _DELETED)

    def __len__(self) -> int:
        return sum(1 for _ in self)

    def copy(self) -> dict[str, Any]:
        """A plain dict of the same items."""
        return dict(self.items())

    def __repr__(self) -> str:
        return repr(self.copy())


#: What a deleted key of a :class:`StepInfo` holds.
_DELETED = object()


class ButterflyVecEnv(VecEnv):
    """``num_envs`` rolling-task envs in one native batch (see the module docstring)."""

    def __init__(self, num_envs: int = 8, max_episode_steps: int | None = MAX_EPISODE_STEPS, num_threads: int | None = None,
                 render_mode: str | None = None, **kwargs: Any) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs = {num_envs!r} is invalid: must be an integer >= 1")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode = {render_mode!r} is invalid: must be None or 'rgb_array'")
        self.config = RollConfig(**kwargs)
        self._batch = self.config.batch(int(num_envs), max_episode_steps=check_count("max_episode_steps", max_episode_steps, 1, none=True),
                                        autoreset="same_step", num_threads=check_count("num_threads", num_threads, 1, none=True))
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
        columns = b.infos()
        columns["TimeLimit.truncated"] = b.truncated & ~b.terminated
        infos = [StepInfo(columns, i) for i in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = b.final_obs[i].copy()
        return b.obs.copy(), b.rewards.astype(np.float32), dones, infos

    @property
    def batch(self):
        """The native :class:`butterfly_gym.Batch` the envs run in (for what the VecEnv API has no
        call for, such as ``Batch.observe_as`` and ``Batch.state``)."""
        return self._batch

    def set_robot_scale(self, scale: float) -> None:
        """Width in [0, 1] of the robot distribution for episodes that start from now on (see
        ``butterfly_gym.randomization``); a curriculum calls it during training."""
        self._batch.set_robot_scale(float(scale))

    def set_target_speed(self, speed: float | None) -> None:
        """The rolling speed [rad/s] the reward tracks from the next step on (None: maximal
        progress); a curriculum on the gait calls it during training."""
        self._batch.set_target_speed(None if speed is None else float(speed))
        self.config = dataclasses.replace(self.config, target_speed=speed)

    @property
    def robot_scale(self) -> float | None:
        """Width of the robot distribution (None without it)."""
        return self._batch.robot_scale()

    def episode_physics(self, index: int) -> np.ndarray:
        """The physics that episode ``index`` drew, in the order and units of
        :data:`PHYSICS_NAMES`."""
        params = self._batch.simulator(index).params
        return np.array([1e3 * params.frame_inertia, params.friction_static, params.friction_kinetic, params.restitution,
                         1e3 * params.frame_coulomb, 1e3 * params.ball_mass, 1e3 * self._batch.max_torque(index),
                         self._batch.latency(index), self._batch.observation_noise(index)])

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


class VecExtraColumns(VecEnvWrapper):
    """Appends per-env columns ``self.columns`` (bounded by ``low``, ``high``) to every
    observation; an env whose episode ends gets its finished episode's columns in
    ``infos[i]["terminal_observation"]``, then :meth:`restart` sets them for the new episode."""

    def __init__(self, venv: VecEnv, low: np.ndarray, high: np.ndarray) -> None:
        box = venv.observation_space
        space = spaces.Box(np.concatenate([box.low, low.astype(box.dtype)]), np.concatenate([box.high, high.astype(box.dtype)]),
                           dtype=box.dtype)
        super().__init__(venv, observation_space=space)
        self.columns = np.zeros((venv.num_envs, len(low)), dtype=box.dtype)

    @abstractmethod
    def restart(self, index: int) -> None:
        """Sets the columns of env ``index`` for the episode it starts."""

    def _with_columns(self, obs: np.ndarray) -> np.ndarray:
        return np.concatenate([obs, self.columns], axis=1)

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        for i in range(self.num_envs):
            self.restart(i)
        return self._with_columns(obs)

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for i in np.flatnonzero(dones):
            if "terminal_observation" in infos[i]:
                infos[i]["terminal_observation"] = np.concatenate([infos[i]["terminal_observation"], self.columns[i]])
            self.restart(i)
        return self._with_columns(obs), rewards, dones, infos


#: Longest action history :class:`VecActionHistory` keeps [control steps].
MAX_HISTORY = 1000


class VecActionHistory(VecExtraColumns):
    """Appends the last ``length`` actions (oldest first, zeros before an episode's first step)
    to every observation: under a sensing delay of ``d`` steps the policy observes a state from
    before its last ``d`` actions, and this tells it what they were. Terminal observations in
    ``infos`` get the finished episode's actions."""

    def __init__(self, venv: VecEnv, length: int) -> None:
        self.length = check_count("length", length, 1, highest=MAX_HISTORY)
        super().__init__(venv, np.full(self.length, -1.0), np.full(self.length, 1.0))

    def restart(self, index: int) -> None:
        self.columns[index] = 0.0

    def step_async(self, actions: np.ndarray) -> None:
        a = check_actions(actions, self.num_envs)
        self.columns = np.roll(self.columns, -1, axis=1)
        self.columns[:, -1] = a
        self.venv.step_async(actions)


class VecMirror(VecEnvWrapper):
    """Mirrors every env whose command is backward (:mod:`butterfly_gym.mirror`): its observation
    (the whole stack, its appended actions included) times ``factors`` and its action's sign
    turned, so that the policy meets forward commands only. Wrap it outside the action history
    and the frame stack; the factors and the command's column from
    :func:`butterfly_gym.mirror.signs` and :func:`butterfly_gym.mirror.command_column`."""

    def __init__(self, venv: VecEnv, factors: np.ndarray, column: int) -> None:
        factors = np.asarray(factors, dtype=venv.observation_space.dtype)
        if factors.shape != venv.observation_space.shape:
            raise ValueError(f"factors must have the observation's shape {venv.observation_space.shape}, got {factors.shape}")
        super().__init__(venv)
        self.factors, self.column = factors, int(column)
        self.flipped = np.zeros(venv.num_envs, dtype=bool)

    def _mirror(self, obs: np.ndarray) -> np.ndarray:
        obs, self.flipped = mirror.mirrored(obs, self.factors, self.column)
        return obs

    def reset(self) -> np.ndarray:
        return self._mirror(self.venv.reset())

    def step_async(self, actions: np.ndarray) -> None:
        a = np.array(actions, dtype=np.float32).reshape(self.num_envs, -1)
        a[self.flipped] *= -1.0
        self.venv.step_async(a)

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for i in np.flatnonzero(dones):
            if "terminal_observation" in infos[i]:
                infos[i]["terminal_observation"] = mirror.mirrored(infos[i]["terminal_observation"][None], self.factors,
                                                                   self.column)[0][0]
        return self._mirror(obs), rewards, dones, infos


class VecPhysics(VecExtraColumns):
    """Appends each episode's physics (:data:`PHYSICS_NAMES`) to its observations, for a critic
    that knows what the actor must infer (:class:`PrivilegedCriticPolicy`): a value function that
    sees the friction and the delay tells a hard episode from a bad action. Wrap it outside the
    frame stack, so that the physics are the observation's last columns. Terminal observations
    in ``infos`` get the finished episode's physics."""

    def __init__(self, venv: VecEnv) -> None:
        base = venv.unwrapped
        if not isinstance(base, ButterflyVecEnv):
            raise TypeError(f"VecPhysics needs a ButterflyVecEnv inside, got {type(base).__name__}")
        super().__init__(venv, np.zeros(len(PHYSICS_NAMES)), np.full(len(PHYSICS_NAMES), np.inf))
        self.base = base

    def restart(self, index: int) -> None:
        self.columns[index] = self.base.episode_physics(index)


class ActorColumns(BaseFeaturesExtractor):
    """The first ``columns`` entries of the flattened observation: what the actor sees."""

    def __init__(self, observation_space: spaces.Box, columns: int) -> None:
        super().__init__(observation_space, columns)
        self.columns = columns

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return observations.flatten(1)[:, : self.columns]


class SplitMlp(nn.Module):
    """An actor and a critic MLP on inputs of different widths (SB3's ``MlpExtractor`` takes
    one width for both)."""

    def __init__(self, actor_dim: int, critic_dim: int, net_arch: list[int] | dict[str, list[int]], activation_fn: type[nn.Module]) -> None:
        super().__init__()
        pi, vf = (net_arch["pi"], net_arch["vf"]) if isinstance(net_arch, dict) else (net_arch, net_arch)
        self.policy_net = nn.Sequential(*create_mlp(actor_dim, -1, list(pi), activation_fn))
        self.value_net = nn.Sequential(*create_mlp(critic_dim, -1, list(vf), activation_fn))
        self.latent_dim_pi = pi[-1] if pi else actor_dim
        self.latent_dim_vf = vf[-1] if vf else critic_dim

    def forward_actor(self, features: torch.Tensor) -> torch.Tensor:
        return self.policy_net(features)

    def forward_critic(self, features: torch.Tensor) -> torch.Tensor:
        return self.value_net(features)


class PrivilegedCriticPolicy(ActorCriticPolicy):
    """SB3's MLP actor-critic whose actor reads all but the last ``privileged`` observation
    columns and whose critic reads all of them (an asymmetric actor-critic: Pinto et al. 2018).
    With :class:`VecPhysics` outermost, the critic learns the value of each episode's physics
    while the actor stays deployable on what a robot senses; at deployment the last columns can
    be anything (zeros), the actor never reads them."""

    def __init__(self, *args: Any, privileged: int = len(PHYSICS_NAMES), **kwargs: Any) -> None:
        if isinstance(privileged, bool) or not isinstance(privileged, int) or privileged < 0:
            raise ValueError(f"privileged = {privileged!r} is invalid: must be an integer >= 0")
        self.privileged = privileged
        super().__init__(*args, **{**kwargs, "share_features_extractor": False})

    def _build_mlp_extractor(self) -> None:
        critic_dim = self.features_dim
        actor_dim = critic_dim - self.privileged
        if actor_dim < 1:
            raise ValueError(f"privileged = {self.privileged} leaves no observation column for the actor (of {critic_dim})")
        self.features_extractor = self.pi_features_extractor = ActorColumns(self.observation_space, actor_dim)
        self.mlp_extractor = SplitMlp(actor_dim, critic_dim, self.net_arch, self.activation_fn).to(self.device)
