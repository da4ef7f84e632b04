"""Replays of a log through the simulator: from a state estimated from the log at a window's start,
the logged torques row by row (each held until the next row's time stamp), the state at every row.

Used by :mod:`butterfly_gym.identify` (least squares over many short windows) and
:mod:`butterfly_gym.validate` (prediction errors at fixed horizons).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from butterfly_gym._native import Params, Plate, SimulationError, Simulator
from butterfly_gym.plates import Butterfly
from butterfly_gym.robot import Robot
from butterfly_gym.robot_logs import LogSegment

__all__ = ["FRAME_FIT_HALF_WIDTH", "BALL_FIT_HALF_WIDTH", "Engine", "Replay", "local_fit", "frame_simulator", "start_state",
           "replay"]

#: Half width [s] of the encoder samples a window's start frame angle and rate are fitted to.
FRAME_FIT_HALF_WIDTH = 0.015
#: Half width [s] of the camera frames a window's start ball angle and rate are fitted to.
BALL_FIT_HALF_WIDTH = 0.03
#: Distance of the ball [m] from the axis in a frame-only replay (far beyond any plate).
FAR = 1.0


@dataclass(frozen=True)
class Replay:
    """The simulated rows of a window: times [s] (the segment's) and ``q``, ``qd`` (n, 4); rows
    after a refused state or a simulation error are NaN."""

    time: np.ndarray
    q: np.ndarray
    qd: np.ndarray


def local_fit(t: np.ndarray, y: np.ndarray, t0: float, half_width: float) -> tuple[float, float]:
    """Value and rate at ``t0`` of the least-squares quadratic through the samples within
    ``half_width`` [s] of it (a line where fewer than 5 samples)."""
    near = np.abs(t - t0) <= half_width
    if near.sum() < 2:
        raise ValueError(f"fewer than 2 samples within {half_width} s of t = {t0} s")
    degree = 2 if near.sum() >= 5 else 1
    coef = np.polyfit(t[near] - t0, y[near], degree)
    return float(coef[-1]), float(coef[-2])


#: What builds a simulator for replays from a robot's parameters and plate: this package's
#: ``Simulator`` by default; anything with its ``set_state``, ``step``, ``state``,
#: ``rolling_state`` and ``rest_state`` will do (``butterfly_gym.mujoco_peer.MujocoRobot``).
Engine = Callable[[Params, Plate], Any]


def frame_simulator(params: Params, engine: Engine = Simulator) -> Any:
    """A simulator of the frame alone: no gravity, the ball at rest far from the plate, in flight,
    so that the frame obeys its own law exactly."""
    return engine(params.replace(gravity=0.0), Butterfly())


def start_state(sim: Any, segment: LogSegment, robot: Robot, t0: float) -> tuple[np.ndarray, np.ndarray]:
    """The state ``(q, qd)`` at ``t0`` [s] estimated from the log: frame angle and rate by a local
    fit of the encoder, and with a ball, its angle and rate by a local fit of the camera's frames
    (rolling on the plate); without one, a ball far away at rest."""
    theta_log = robot.camera.frame_angle(segment.theta)
    theta, rate = local_fit(segment.time, theta_log, t0, FRAME_FIT_HALF_WIDTH)
    if not segment.has_ball:
        return np.array([theta, FAR, theta, 0.0]), np.array([rate, 0.0, rate, -rate])
    shown, varphi, _ = robot.camera.ball_angle(segment)
    phi, phi_rate = local_fit(shown, varphi, t0, BALL_FIT_HALF_WIDTH)
    return sim.rolling_state(phi, theta, phi_rate, rate)


def replay(sim: Any, segment: LogSegment, robot: Robot, start: int, stop: int) -> Replay:
    """Replays rows ``start`` to ``stop`` of ``segment`` from the state estimated at row ``start``."""
    t = segment.time
    q, qd = start_state(sim, segment, robot, float(t[start]))
    n = stop - start
    qs, qds = np.full((n, 4), np.nan), np.full((n, 4), np.nan)
    try:
        sim.set_state(q, qd)
    except (ValueError, SimulationError):
        return Replay(t[start:stop], qs, qds)
    qs[0], qds[0] = sim.state()
    for i in range(1, n):
        dt = t[start + i] - t[start + i - 1]
        if dt > 0.0:
            try:
                sim.step(float(segment.torque[start + i - 1]), float(dt))
            except (ValueError, SimulationError):
                return Replay(t[start:stop], qs, qds)
        qs[i], qds[i] = sim.state()
    return Replay(t[start:stop], qs, qds)
