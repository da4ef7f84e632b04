"""Batched evaluation of agents on ButterflyRoll-v0: episodes, their gait statistics, summaries.

All episodes of one evaluation step together in one native batch (the policy acts on all of
them in one forward pass), each seeded as a single env reset with that seed would be, so that
results equal a loop over ``gym.make(...).reset(seed=s)`` episodes and cost a fraction of it.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from butterfly_gym import MAX_EPISODE_STEPS, policies
from butterfly_gym.controllers import OnObservation, RandomTorque, TransverseLQR, VirtualConstraint, ZeroTorque, transverse_design
from butterfly_gym.envs.config import MODES, BatchBuffers, RollConfig, check_count
from butterfly_gym.estimation import distribution_settings

#: Test episodes use seeds TEST_SEED + i, validation episodes VALIDATION_SEED + i; training never
#: uses either range (its envs are seeded from the config's small seeds).
TEST_SEED = 1_000_000
VALIDATION_SEED = 2_000_000
#: The real robot's gait (docs/physics.md section 2): half lap [s], frame revolution [s], torque [N m].
ROBOT_ENVELOPE = {"half_lap_s": (1.4, 2.1), "frame_revolution_s": (2.9, 4.4), "max_abs_u": (0.0, 0.031)}
#: The robot distribution at its hardest for a policy: the longest sensing delay (2 control
#: steps) with the low-friction end (static 0.2-0.4, kinetic 0.2-0.3), the rest drawn as usual.
#: A memoryless policy fails most here; the sweep validates and tests on it.
STRESS = {"domain_randomization": "robot",
          "robot_ranges": {"latency": (2, 2), "friction_static": (0.2, 0.4), "friction_kinetic": (0.2, 0.3)}}
FLIGHT, SLIP = MODES.index("flight"), MODES.index("slip")
#: Success: at least this many laps [laps] and no drop.
SUCCESS_LAPS = 3
#: Clean success: success with no step in flight and at most this share of the time slipping.
CLEAN_SLIP_FRACTION = 0.05
#: The error [s] of a camera latency the identification gives (its bound on synthetic logs,
#: docs/robot.md): how late a controller's estimator told the episode's sensors assumes it.
KNOWN_LATENCY_ERROR = 1e-3
#: A change of command is followed once the ball's speed over the last FOLLOW_WINDOW [s] is within
#: FOLLOW_TOLERANCE of the new command.
FOLLOW_WINDOW, FOLLOW_TOLERANCE = 0.5, 0.1
#: The time [s] a change of command is given to be followed (the commanded-pace goal's 2 s).
FOLLOW_DEADLINE = 2.0
CONTROLLERS = {"classical": VirtualConstraint, "transverse_lqr": TransverseLQR, "zero": ZeroTorque, "random": RandomTorque}


class PolicyAgent:
    """A saved policy through :func:`butterfly_gym.policies.load` (numpy; its normalization,
    action history and frame stack as its ``config.yaml`` says), or a policy in memory (a
    :class:`butterfly_gym.policies.Policy`), acting on a batch of observations. An SB3 run
    without ``policy.npz`` is exported first (which needs SB3)."""

    def __init__(self, source: Path | policies.Policy) -> None:
        if isinstance(source, policies.Policy):
            self.policy, self.name = source, f"policy ({source.name})"
            return
        folder = Path(source)
        if not (folder / "policy.npz").exists() and (folder / "model.zip").exists():
            policies.export_sb3(folder)
        self.policy = policies.load(folder)
        self.name = f"policy ({folder.name})"

    def start(self, obs: np.ndarray, config: RollConfig, sensors: Callable[[int], dict[str, float]]) -> None:
        """New episodes in every env: empty action histories and stacks."""
        self.policy.reset()

    def act(self, obs: np.ndarray, states: Any) -> np.ndarray:
        return self.policy(obs)[:, 0].astype(np.float64)


def told_sensors(sensors: dict[str, float], latency_error: float) -> dict[str, float]:
    """The estimator's settings of an episode's ``sensors`` (``RollEnv.sensors``) as a lab that
    has identified its own camera knows them: its noise and the encoder's resolution, and its
    latency ``latency_error`` [s] late."""
    return {"camera_noise": sensors["camera_noise"], "encoder_resolution": sensors["encoder_resolution"],
            "camera_latency": sensors["camera_latency"] + latency_error}


def check_told(latency_error: float | None, distribution: bool) -> None:
    """An estimator is told an episode's own sensors or set for the distribution's, not both."""
    if latency_error is not None and distribution:
        raise ValueError("latency_error tells the sensors, distribution does not: give one of them")


def estimator_settings(config: RollConfig, sensors: dict[str, float], latency_error: float | None = None,
                       distribution: bool = False) -> dict[str, float]:
    """What a controller's estimator is told of an episode with ``sensors`` (``RollEnv.sensors``):
    nothing (the nominal sensors), with ``latency_error`` [s] the episode's own
    (:func:`told_sensors`), with ``distribution`` the robot distribution's
    (``estimation.distribution_settings``: none told, the latency learned)."""
    check_told(latency_error, distribution)
    if distribution:
        return distribution_settings(config)
    return {} if latency_error is None else told_sensors(sensors, latency_error)


class ControllerAgent:
    """A named controller of ``butterfly_gym.controllers``, one instance per env, acting on the
    env's observation (:class:`butterfly_gym.controllers.OnObservation`: the exact-state
    observations decoded, the sensors through an estimator of the env's nominal robot, told
    what :func:`estimator_settings` gives for ``latency_error`` and ``distribution``); the
    transverse LQR is designed for that robot."""

    def __init__(self, name: str, latency_error: float | None = None, distribution: bool = False) -> None:
        check_told(latency_error, distribution)
        self.name, self.factory, self.controllers = name, CONTROLLERS[name], []
        self.latency_error, self.distribution = latency_error, distribution

    def make(self, config: RollConfig):
        """A controller for an env of ``config``."""
        if self.factory is not TransverseLQR:
            return self.factory()
        design = transverse_design(params=config.params, plate=config.plate) if config.robot is not None else None
        return TransverseLQR(hold=config.control_period, design=design)

    def start(self, obs: np.ndarray, config: RollConfig, sensors: Callable[[int], dict[str, float]]) -> None:
        """New episodes in every env; ``sensors(i)`` the sensors of env ``i``'s episode."""
        count = obs.shape[0]
        told = ([estimator_settings(config, sensors(i), self.latency_error, self.distribution) for i in range(count)]
                if config.observation_mode == "sensors" else [{}] * count)
        self.controllers = [OnObservation.for_env(config, self.make(config), **t) for t in told]
        for i, c in enumerate(self.controllers):
            c.reset(obs[i], TEST_SEED + i)

    def act(self, obs: np.ndarray, states: Any) -> np.ndarray:
        return np.array([c(obs[i]) for i, c in enumerate(self.controllers)])


def run_episodes(agent, count: int, env_kwargs: dict[str, Any], seed: int = TEST_SEED, max_episode_steps: int = MAX_EPISODE_STEPS,
                 record: bool = False) -> list[dict[str, Any]]:
    """``count`` episodes seeded ``seed + i``, stepped together; one dict of gait statistics each
    (and the trajectory of the first when ``record``); with a commanded pace, the time each change
    of command took to follow (:func:`follow_times`)."""
    check_count("max_episode_steps", max_episode_steps, 1)
    check_count("count", count, 1)
    config = RollConfig(**env_kwargs)
    # next-step autoreset: a finished episode's last state stays until the next step
    batch = config.batch(count, max_episode_steps=max_episode_steps, autoreset="next_step")
    buffers = BatchBuffers(batch, config.observation_space().dtype)
    for i in range(count):
        buffers.reset(i, seed + i, None)
    names = buffers.names
    col = {n: names.index(n) for n in ("mode", "laps", "torque", "impacts", "command")}
    commanded = config.command_speeds is not None
    paces: list[list[tuple[float, float]]] = [[] for _ in range(count)]
    agent.start(buffers.obs, config, batch.sensors)
    q0 = np.array([batch.state(i)[0] for i in range(count)])
    steps = np.zeros(count, dtype=int)
    flight, slipping, impacts = np.zeros(count), np.zeros(count), np.zeros(count)
    sum_u, max_u = np.zeros(count), np.zeros(count)
    crossings: list[list[float]] = [[] for _ in range(count)]
    results: list[dict[str, Any] | None] = [None] * count
    rows, frames, renderer = [], [], None
    alive = np.ones(count, dtype=bool)
    period = config.control_period
    while alive.any():
        actions = agent.act(buffers.obs, batch.state)
        buffers.step(np.clip(actions, -1.0, 1.0))
        info = buffers.info
        live = alive
        steps[live] += 1
        mode = info[:, col["mode"]]
        flight[live] += mode[live] == FLIGHT
        slipping[live] += mode[live] == SLIP
        impacts[live] += info[live, col["impacts"]]
        u = np.abs(info[:, col["torque"]])
        sum_u[live] += u[live]
        max_u[live] = np.maximum(max_u[live], u[live])
        for i in np.flatnonzero(live):
            while info[i, col["laps"]] * 2.0 >= len(crossings[i]) + 1:
                crossings[i].append(steps[i] * period)
            if commanded:
                paces[i].append((float(info[i, col["command"]]), float(batch.state(i)[0][2])))
        if record and alive[0]:
            if renderer is None:
                from butterfly_gym.render import Renderer

                renderer = Renderer()
            q = batch.state(0)[0]
            renderer.record(q)
            rows.append((steps[0] * period, *q, MODES[int(mode[0])], float(info[0, col["torque"]])))
            if steps[0] % 4 == 0:
                frames.append(renderer.frame(batch.simulator(0), float(actions[0])))
        done = live & (buffers.terminated | buffers.truncated)
        for i in np.flatnonzero(done):
            laps = commanded_laps(paces[i], q0[i, 2]) if commanded else float(info[i, col["laps"]])
            theta_end = batch.state(i)[0][0]
            half = np.diff([0.0, *crossings[i]])
            revolutions = abs(theta_end - q0[i, 0]) / (2.0 * np.pi)
            duration = steps[i] * period
            success = bool(laps >= SUCCESS_LAPS and not buffers.terminated[i])
            results[i] = {
                "seed": int(seed + i),
                "success": success,
                "clean_success": bool(success and flight[i] == 0 and slipping[i] <= CLEAN_SLIP_FRACTION * steps[i]),
                "laps": laps,
                "half_lap_s": float(half.mean()) if len(half) else float("nan"),
                "rolling_half_lap_s": float(half[1:].mean()) if len(half) > 1 else float("nan"),
                "drop": bool(buffers.terminated[i]),
                "mean_abs_u": float(sum_u[i] / steps[i]),
                "max_abs_u": float(max_u[i]),
                "slip_fraction": float(slipping[i] / steps[i]),
                "flight_fraction": float(flight[i] / steps[i]),
                "impacts_per_lap": float(impacts[i] / max(abs(laps), 1e-9)) if abs(laps) >= 0.5 else float("nan"),
                "frame_revolutions": float(revolutions),
                "frame_revolution_s": float(duration / revolutions) if revolutions >= 0.5 else float("nan"),
                "max_torque_limit": float(batch.max_torque(i)),
            }
            if commanded:
                results[i]["follow_s"] = follow_times(paces[i], period, truncated=bool(buffers.truncated[i]))
            alive[i] = False
    if record:
        results[0]["rows"], results[0]["frames"] = rows, frames
    return results  # type: ignore[return-value]


def follow_times(paces: list[tuple[float, float]], period: float, truncated: bool = False, window: float = FOLLOW_WINDOW,
                 tolerance: float = FOLLOW_TOLERANCE, deadline: float = FOLLOW_DEADLINE) -> list[float]:
    """For each change of command in an episode's ``(command, varphi)`` per step, the time [s]
    until the ball's speed, averaged over the last ``window`` seconds, is within ``tolerance`` of
    the new command (its direction included); ``inf`` where that never came before the next
    change or the episode's end. In an episode ``truncated`` by its time limit, a change less
    than ``deadline`` before the end that was not followed yet is left out: it had no time."""
    command = np.array([c for c, _ in paces])
    varphi = np.array([v for _, v in paces])
    lag = max(1, round(window / period))
    speed = np.full(len(varphi), np.nan)
    speed[lag:] = (varphi[lag:] - varphi[:-lag]) / (lag * period)
    changes = np.flatnonzero(np.diff(command)) + 1
    ends = [*changes[1:], len(command)]
    times = []
    for start, end in zip(changes, ends):
        target = command[start]
        close = np.flatnonzero(np.abs(speed[start:end] - target) <= tolerance * abs(target))
        if len(close):
            times.append(float(close[0] * period))
        elif not (truncated and end == len(command) and (end - start) * period < deadline):
            times.append(float("inf"))
    return times


def commanded_laps(paces: list[tuple[float, float]], start_varphi: float) -> float:
    """Laps rolled in the commanded direction over an episode's ``(command, varphi)`` per step:
    each step's progress signed by that step's command (the task's laps where the direction
    never changes; where it does, progress against an earlier command does not cancel)."""
    command = np.array([c for c, _ in paces])
    varphi = np.array([start_varphi, *(v for _, v in paces)])
    return float(np.sum(np.sign(command) * np.diff(varphi)) / (2.0 * np.pi))


def summarize(name: str, episodes: list[dict[str, Any]]) -> dict[str, Any]:
    """Aggregates episode statistics into one row (means; ``max_abs_u`` the largest)."""
    def mean(key: str) -> float:
        values = [e[key] for e in episodes if np.isfinite(e[key])]
        return float(np.mean(values)) if values else float("nan")

    row = {"agent": name, "episodes": len(episodes)}
    for key in ("success", "clean_success", "laps", "half_lap_s", "rolling_half_lap_s", "drop", "mean_abs_u", "slip_fraction",
                "flight_fraction", "impacts_per_lap", "frame_revolution_s"):
        row[key] = mean(key)
    row["max_abs_u"] = float(np.max([e["max_abs_u"] for e in episodes]))
    follows = [t for e in episodes for t in e.get("follow_s", [])]
    if follows:
        row["changes"] = len(follows)
        row["followed_within_2s"] = float(np.mean(np.array(follows) <= 2.0))
        row["median_follow_s"] = float(np.median(follows))
    return row
