"""Synthetic robot logs: the simulator with known parameters seen through a sensor model and
written in the robot-log format (:mod:`butterfly_gym.robot_logs`), to check identification on a
truth that is known."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from butterfly_gym._native import Simulator
from butterfly_gym.robot import Robot

__all__ = ["Sensors", "write_log"]


@dataclass(frozen=True)
class Sensors:
    """The sensor model: loop period [s] and its jitter (standard deviation [s]), the encoder's
    resolution [rad], and the camera's rate [Hz] (its latency, tilt, zero and noise [m] are the
    robot's :class:`butterfly_gym.robot.Camera`)."""

    loop_period: float = 1.1e-3
    jitter: float = 2e-4
    encoder_resolution: float = 1e-3
    camera_rate: float = 180.0


def write_log(path: str | Path, robot: Robot, torque: Callable[[float, np.ndarray, np.ndarray], float], duration: float,
              start: tuple[np.ndarray, np.ndarray], sensors: Sensors = Sensors(), ball: bool = True, seed: int = 0) -> None:
    """Simulates ``robot`` for ``duration`` [s] from ``start = (q, qd)`` under ``torque(t, q, qd)``
    [N m] (held over each loop period) and writes what its sensors see to ``path``. Without
    ``ball`` the camera columns are 0, as in a log without the ball."""
    rng = np.random.default_rng(seed)
    sim = Simulator(robot.params, robot.plate())
    sim.set_state(*start)
    cam = robot.camera
    steps = rng.normal(sensors.loop_period, sensors.jitter, size=int(duration / sensors.loop_period) + 1)
    times = np.concatenate([[0.0], np.cumsum(np.clip(steps, 0.2 * sensors.loop_period, None))])
    times = times[times <= duration]
    states, torques = [], []
    for i, t in enumerate(times):
        q, qd = sim.state()
        states.append(q)
        torques.append(float(torque(float(t), q, qd)))
        if i + 1 < len(times):
            sim.step(torques[-1], float(times[i + 1] - t))
    q = np.array(states)
    encoder = q[:, 0] + cam.encoder_offset - cam.tilt
    encoder = np.round(encoder / sensors.encoder_resolution) * sensors.encoder_resolution
    rows = np.column_stack([times, torques, encoder, np.zeros((len(times), 2))])
    columns = "t_s,torque_Nm,theta_rad,x_m,y_m"
    if ball:
        # a frame arrives at the first row of each camera period and shows the ball as it was
        # ``latency`` before that row; the rows after it hold it
        arrivals = np.flatnonzero(np.diff(np.floor(times * sensors.camera_rate), prepend=-1.0) > 0)
        shown = times[arrivals] - cam.latency
        qs = np.column_stack([np.interp(shown, times, q[:, k]) for k in range(3)])
        xy = cam.to_camera(qs[:, 1], qs[:, 2], qs[:, 0]) + rng.normal(0.0, cam.noise, size=(len(arrivals), 2))
        latest = np.searchsorted(arrivals, np.arange(len(times)), side="right") - 1
        rows[:, 3:5] = xy[latest]
        rows = rows[times >= cam.latency]
    np.savetxt(path, rows, delimiter=",", header=columns, comments="", fmt="%.9g")
