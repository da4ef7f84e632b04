"""Keyword arguments shared by the single and vector rolling envs, checked once here."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding

from butterfly_gym import checks
from butterfly_gym._native import (
    BOOL_INFOS,
    COMMAND_SCALE,
    CONTACT_MODES,
    ENCODED_LIMITS,
    INTEGER_INFOS,
    MAX_COMMAND_SPEED,
    RAW_BOUND,
    SENSORS_LIMITS,
    TASK_DEFAULTS,
    Batch,
    Params,
    Plate,
    check_task,
)
from butterfly_gym.plates import Butterfly
from butterfly_gym.randomization import robot_ranges
from butterfly_gym.robot import as_robot

#: Contact mode names, indexed by the ``mode`` info column (from the core).
MODES = tuple(CONTACT_MODES)
#: The sensor settings: from a robot's :class:`butterfly_gym.robot.Camera` where it knows them.
SENSOR_SETTINGS = ("encoder_resolution", "camera_rate", "camera_latency", "camera_noise")


@dataclass(frozen=True)
class RollConfig:
    """The validated arguments of ``ButterflyRoll-v0`` (defaults as documented on the env)."""

    params: Params = field(default_factory=Params)
    plate: Plate = field(default_factory=Butterfly)
    control_period: float = TASK_DEFAULTS["control_period"]
    max_torque: float = TASK_DEFAULTS["max_torque"]
    direction: str = "forward"
    target_speed: float | None = None
    command_speeds: tuple[float, float] | None = None
    command_period: float | None = None
    progress_weight: float = TASK_DEFAULTS["progress_weight"]
    torque_cost: float = TASK_DEFAULTS["torque_cost"]
    drop_penalty: float = TASK_DEFAULTS["drop_penalty"]
    flight_cost: float = TASK_DEFAULTS["flight_cost"]
    slip_cost: float = TASK_DEFAULTS["slip_cost"]
    drop_distance: float = TASK_DEFAULTS["drop_distance"]
    reset_angle: float = TASK_DEFAULTS["reset_angle"]
    reset_rate: float = TASK_DEFAULTS["reset_rate"]
    observation_mode: str = "encoded"
    domain_randomization: bool | str | dict[str, tuple[float, float]] | None = None
    robot_ranges: dict[str, Any] | None = None
    observation_noise: float = TASK_DEFAULTS["observation_noise"]
    latency: int = 0
    robot: Any = None
    encoder_resolution: float | None = None
    camera_rate: float | None = None
    camera_latency: float | None = None
    camera_noise: float | None = None

    def __post_init__(self) -> None:
        known: dict[str, float] = {}
        if self.robot is not None:
            robot = as_robot(self.robot)
            # the robot's own params and plate are what a copy of this config carries
            defaults = self.params == Params() and repr(self.plate) == repr(Butterfly())
            own = self.params == robot.params and repr(self.plate) == repr(robot.plate())
            if not (defaults or own):
                raise ValueError("robot sets params and plate: give robot or params/plate, not both")
            object.__setattr__(self, "params", robot.params)
            object.__setattr__(self, "plate", robot.plate())
            known = robot.camera.sensors()
        for name in SENSOR_SETTINGS:
            if getattr(self, name) is None:
                object.__setattr__(self, name, known.get(name, TASK_DEFAULTS[name]))
        if not isinstance(self.params, Params):
            raise TypeError(f"params must be a butterfly_gym.Params, got {type(self.params).__name__}")
        if not isinstance(self.plate, Plate):
            raise TypeError(f"plate must be a butterfly_gym.Plate (see butterfly_gym.plates), got {type(self.plate).__name__}")
        check_task(observation_mode=self.observation_mode, **self.task_kwargs())
        if self.command_speeds is not None:
            object.__setattr__(self, "command_speeds", tuple(float(speed) for speed in self.command_speeds))

    @property
    def raw(self) -> bool:
        """Whether observations are the raw float64 state."""
        return self.observation_mode == "raw"

    def task_kwargs(self) -> dict[str, Any]:
        """The task's keyword arguments of :class:`butterfly_gym.Batch` (checked by the core)."""
        return dict(
            direction=self.direction,
            command_speeds=self.command_speeds,
            command_period=self.command_period,
            target_speed=self.target_speed,
            domain_randomization=self.domain_randomization,
            robot_ranges=robot_ranges(self.plate, self.robot_ranges, self.params if self.robot is not None else None)
            if self.domain_randomization == "robot" else self.robot_ranges,
            latency=self.latency,
            **{name: getattr(self, name) for name in TASK_DEFAULTS},
        )

    def batch(self, num_envs: int, **batch_kwargs: Any) -> Batch:
        """A native batch of ``num_envs`` episodes with these settings."""
        return Batch(num_envs, params=self.params, plate=self.plate, observation=self.observation_mode,
                     **self.task_kwargs(), **batch_kwargs)

    def observation_space(self) -> spaces.Box:
        """The observation space of one env."""
        command = [] if self.command_speeds is None else [MAX_COMMAND_SPEED / COMMAND_SCALE]
        if self.raw:
            return spaces.Box(-RAW_BOUND, RAW_BOUND, shape=(8 + len(command),), dtype=np.float64)
        limits = np.array([*(SENSORS_LIMITS if self.observation_mode == "sensors" else ENCODED_LIMITS), *command], dtype=np.float32)
        return spaces.Box(-limits, limits, dtype=np.float32)

    @staticmethod
    def action_space() -> spaces.Box:
        """The action space of one env: normalized torque."""
        return spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)


def check_count(name: str, value: Any, lowest: int, none: bool = False, highest: int = 2**62) -> int | None:
    """An integer argument in ``[lowest, highest]`` (or None where ``none``), else a
    ``TypeError`` or ``ValueError`` naming it and its range."""
    if value is None and none:
        return None
    allowed = f"an integer in [{lowest}, {highest}]" + (" or None" if none else "")
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be {allowed}, got {value!r}")
    if not lowest <= value <= highest:
        raise ValueError(f"{name} = {value} is invalid: must be {allowed}")
    return int(value)


def check_seeds(seed: Any, count: int) -> list[int | None]:
    """The per-env seeds of a vector reset: an int (``seed + i``), None, or one seed (an int
    >= 0 or None) per env; clear errors otherwise."""
    if seed is None:
        return [None] * count
    if checks.is_real(seed) and isinstance(seed, (int, np.integer)):
        first = checks.seed("seed", seed)
        return [first + i for i in range(count)]
    if not isinstance(seed, (list, tuple, np.ndarray)):
        raise TypeError(f"seed must be an int, None or a list of {count} ints, got {seed!r}")
    if len(seed) != count:
        raise ValueError(f"seed must be an int, None or a list of {count} seeds, got {len(seed)}")
    return [checks.seed(f"seed[{i}]", s) for i, s in enumerate(seed)]


def check_actions(actions: Any, count: int) -> np.ndarray:
    """Actions as float64 of shape ``(count,)``, clipped to [-1, 1]; clear errors otherwise."""
    if isinstance(actions, np.ndarray) and actions.dtype.kind == "c":
        raise TypeError(f"action must be real numbers with shape ({count}, 1), got dtype {actions.dtype}")
    try:
        a = np.asarray(actions, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise TypeError(f"action must be numeric with shape ({count}, 1), got {actions!r}") from err
    if a.size != count or (a.ndim > 0 and a.shape not in ((count,), (count, 1), (1,) if count == 1 else (count,))):
        raise ValueError(f"action must have shape ({count}, 1) (one normalized torque per env), got shape {a.shape}")
    a = a.reshape(count)
    if not np.isfinite(a).all():
        raise ValueError(f"action must be finite, got {a}")
    return np.clip(a, -1.0, 1.0)


def check_action(action: Any) -> float:
    """The action of a single env as a float clipped to [-1, 1]; the errors of
    :func:`check_actions` otherwise."""
    return float(check_actions(action, 1)[0])


def check_state_option(options: dict[str, Any] | None) -> tuple[np.ndarray, np.ndarray] | None:
    """The ``options={"state": (q, qd)}`` of reset, checked; None without it."""
    if options is None:
        return None
    if not isinstance(options, dict):
        raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
    unknown = set(options) - {"state", "reset_mask"}
    if unknown:
        raise ValueError(f"unknown reset options {sorted(unknown)}; supported: 'state' = (q, qd)")
    if "state" not in options:
        return None
    state = options["state"]
    if not (isinstance(state, (tuple, list)) and len(state) == 2):
        raise ValueError("options['state'] must be a pair (q, qd) of 4 numbers each")
    q, qd = (np.asarray(x, dtype=np.float64).reshape(-1) for x in state)
    if q.shape != (4,) or qd.shape != (4,):
        raise ValueError(f"options['state'] must be (q, qd) with 4 numbers each, got shapes {q.shape}, {qd.shape}")
    return q, qd


class BatchBuffers:
    """The persistent numpy buffers a native batch steps into, and the seeding rule.

    Seeding as Gymnasium's rules say: a sub-env's first reset, and any reset given a seed,
    seed its ``np_random`` and draw the Rust generator's seed from it; other resets continue
    the Rust generator, as autoresets do.
    """

    def __init__(self, batch: Batch, dtype: np.dtype) -> None:
        n, dim = batch.num_envs, batch.obs_dim
        self.batch = batch
        self.obs = np.zeros((n, dim), dtype=dtype)
        self.final_obs = np.zeros((n, dim), dtype=dtype)
        self.rewards = np.zeros(n)
        self.terminated = np.zeros(n, dtype=bool)
        self.truncated = np.zeros(n, dtype=bool)
        self.reset_flags = np.zeros(n, dtype=bool)
        self.names = batch.info_names()
        # the scalar info columns, then q and qd (4 each)
        self.info = np.zeros((n, len(self.names) + 8))
        self.rngs: list[np.random.Generator | None] = [None] * n

    def reset(self, index: int, seed: int | None, state: tuple[np.ndarray, np.ndarray] | None) -> np.random.Generator:
        """Resets sub-env ``index`` into ``obs[index]``; returns its ``np_random``."""
        fresh = seed is not None or self.rngs[index] is None
        if fresh:
            self.rngs[index], _ = seeding.np_random(seed)
        rng = self.rngs[index]
        rust_seed = int(rng.integers(0, 2**63)) if fresh else None
        q, qd = (None, None) if state is None else (state[0].tolist(), state[1].tolist())
        self.batch.reset(index, self.obs[index], seed=rust_seed, q=q, qd=qd)
        start = self.batch.info(index)
        self.info[index] = [*(start[name] for name in self.names), *start["q"], *start["qd"]]
        return rng

    def step(self, actions: np.ndarray) -> None:
        """Steps the batch under checked ``actions`` into the buffers."""
        self.batch.step(actions, self.obs, self.final_obs, self.rewards, self.terminated, self.truncated, self.reset_flags, self.info)

    def infos(self) -> dict[str, np.ndarray]:
        """The info of every episode as per-episode arrays (new ones), keyed as the single env's
        info: the core's ``INTEGER_INFOS`` as int64, its ``BOOL_INFOS`` as bool, ``q`` and ``qd`` of shape
        ``(num_envs, 4)``."""
        out: dict[str, np.ndarray] = {}
        for j, name in enumerate(self.names):
            column = self.info[:, j]
            if name in BOOL_INFOS:
                out[name] = column != 0.0
            else:
                out[name] = column.astype(np.int64) if name in INTEGER_INFOS else column.copy()
        k = len(self.names)
        out["q"], out["qd"] = self.info[:, k:k + 4].copy(), self.info[:, k + 4:].copy()
        return out
