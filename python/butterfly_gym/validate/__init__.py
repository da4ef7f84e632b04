"""A robot's parameters judged against its logs (docs/robot.md):

- frame step responses: the RMS error of the frame's rate, each run without the ball replayed from
  its start (long runs in windows of :data:`FRAME_HORIZON`);
- short-horizon prediction: from the state the log gives every :data:`PREDICTION_SPACING` s, the
  logged torques replayed, the errors of the ball's position, ``varphi`` and ``theta`` at each of
  :data:`HORIZONS`, beside a constant-velocity extrapolation from the same fits;
- the free oscillation of a ball with the frame held: half periods and amplitude drops of the log
  and of one replay of the whole log from its start, compared at the log's amplitudes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from butterfly_gym._native import Simulator
from butterfly_gym.replay import BALL_FIT_HALF_WIDTH, FRAME_FIT_HALF_WIDTH, frame_simulator, local_fit, replay
from butterfly_gym.robot import Robot
from butterfly_gym.robot_logs import LogSegment

__all__ = ["HORIZONS", "frame_errors", "prediction_errors", "oscillation", "validate", "log_rate"]

#: Prediction horizons [s].
HORIZONS = (0.05, 0.1, 0.2, 0.5)
#: Spacing [s] of the prediction windows' starts.
PREDICTION_SPACING = 0.25
#: Window [s] of the rate comparison on long runs without the ball.
FRAME_HORIZON = 0.5


def log_rate(t: np.ndarray, y: np.ndarray, half_width: float) -> np.ndarray:
    """The rate of ``y`` at each time of ``t`` by local quadratic fits (see :func:`local_fit`)."""
    return np.array([local_fit(t, y, t0, half_width)[1] for t0 in t])


def frame_errors(segments: Sequence[LogSegment], robot: Robot) -> list[dict]:
    """Per run without the ball: its median torque [N m] and the RMS error of the frame's rate [rad/s]."""
    sim = frame_simulator(robot.params)
    out = []
    for s in segments:
        if s.has_ball:
            continue
        theta = robot.camera.frame_angle(s.theta)
        rate = log_rate(s.time, theta, FRAME_FIT_HALF_WIDTH)
        short = s.duration <= 2.0 * FRAME_HORIZON
        starts = [0] if short else np.searchsorted(s.time, np.arange(0.1, s.time[-1] - FRAME_HORIZON, FRAME_HORIZON))
        errors = []
        for lo in starts:
            hi = len(s.time) if short else int(np.searchsorted(s.time, s.time[lo] + FRAME_HORIZON))
            run = replay(sim, s, robot, int(lo), hi)
            errors.append(run.qd[:, 0] - rate[lo:hi])
        e = np.concatenate(errors)
        out.append({"log": s.name, "torque": float(np.median(s.torque)), "rms_rate_error": float(np.sqrt(np.nanmean(e**2)))})
    return out


def _camera_velocity(segment: LogSegment, robot: Robot, t0: float) -> tuple[np.ndarray, np.ndarray]:
    t, xy = segment.camera()
    shown = t - robot.camera.latency
    fits = [local_fit(shown, xy[:, k], t0, BALL_FIT_HALF_WIDTH) for k in range(2)]
    return np.array([f[0] for f in fits]), np.array([f[1] for f in fits])


def prediction_errors(segments: Sequence[LogSegment], robot: Robot) -> dict:
    """Errors at each horizon of the model and of constant velocity, over all windows of the
    segments with a ball: ``{"model"|"constant_velocity": {quantity: {horizon: [errors]}}}`` with
    the ball's position [m], ``varphi`` and ``theta`` [rad]."""
    sim = Simulator(robot.params, robot.plate())
    cam = robot.camera
    keys = ("position", "varphi", "theta")
    out = {who: {k: {h: [] for h in HORIZONS} for k in keys} for who in ("model", "constant_velocity")}
    for s in segments:
        if not s.has_ball:
            continue
        shown, varphi, _ = cam.ball_angle(s)
        t, xy = s.camera()
        theta_log = cam.frame_angle(s.theta)
        for t0 in np.arange(s.camera_start + BALL_FIT_HALF_WIDTH, s.time[-1] - max(HORIZONS) - 0.1, PREDICTION_SPACING):
            lo = int(np.searchsorted(s.time, t0))
            hi = int(np.searchsorted(s.time, s.time[lo] + max(HORIZONS) + 0.05))
            run = replay(sim, s, robot, lo, hi)
            start = float(s.time[lo])
            phi0, phi_rate = local_fit(shown, varphi, start, BALL_FIT_HALF_WIDTH)
            th0, th_rate = local_fit(s.time, theta_log, start, FRAME_FIT_HALF_WIDTH)
            p0, v0 = _camera_velocity(s, robot, start)
            for h in HORIZONS:
                k = int(np.argmin(np.abs(shown - (start + h))))
                at = shown[k]
                q = np.array([np.interp(at, run.time, run.q[:, j]) for j in range(4)])
                model_xy = cam.to_camera(q[1:2], q[2:3], q[0:1])[0]
                theta_at = np.interp(at, s.time, theta_log)
                errors = {
                    "model": (np.hypot(*(model_xy - xy[k])), abs(q[2] - varphi[k]), abs(q[0] - theta_at)),
                    "constant_velocity": (np.hypot(*(p0 + v0 * (at - start) - xy[k])),
                                          abs(phi0 + phi_rate * (at - start) - varphi[k]),
                                          abs(th0 + th_rate * (at - start) - theta_at)),
                }
                for who, values in errors.items():
                    for key, value in zip(keys, values):
                        out[who][key][h].append(float(np.nan_to_num(value, nan=np.inf)))
    return out


def _extrema(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the alternating extrema of a smooth oscillation (sign changes of its rate)."""
    rate = np.gradient(y, t)
    turn = np.flatnonzero(np.sign(rate[1:]) != np.sign(rate[:-1]))
    return t[turn], y[turn]


def _half_cycles(t: np.ndarray, y: np.ndarray, smooth: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Amplitude [rad], half period [s] and amplitude drop per half cycle [rad] of each half cycle,
    ``y`` averaged over ``smooth`` [s] first (0: as it is)."""
    if smooth > 0:
        grid = np.arange(t[0], t[-1], smooth / 4)
        y = np.convolve(np.interp(grid, t, y), np.ones(4) / 4, mode="same")
        t = grid
    te, ye = _extrema(t, y)
    keep = np.r_[True, np.abs(np.diff(ye)) > 1e-3]
    te, ye = te[keep], ye[keep]
    swing = np.abs(np.diff(ye))
    amplitude = 0.5 * swing[:-1]
    return amplitude, np.diff(te)[:-1], swing[:-1] - swing[1:]


def oscillation(segments: Sequence[LogSegment], robot: Robot) -> list[dict]:
    """Per segment with a ball and the frame held: the log's half cycles (amplitude, half period,
    drop) beside the replay's half period and drop at the same amplitudes."""
    sim = Simulator(robot.params, robot.plate())
    out = []
    for s in segments:
        if not s.has_ball or np.ptp(s.theta) > 0.0:
            continue
        shown, varphi, _ = robot.camera.ball_angle(s)
        amp, half, drop = _half_cycles(shown, varphi, 0.02)
        run = replay(sim, s, robot, int(np.searchsorted(s.time, s.camera_start + BALL_FIT_HALF_WIDTH)), len(s.time))
        sim_amp, sim_half, sim_drop = _half_cycles(run.time, run.q[:, 2], 0.0)
        order = np.argsort(sim_amp)
        big = amp > 0.02
        out.append({
            "log": s.name,
            "amplitude": amp[big].tolist(),
            "half_period": half[big].tolist(),
            "drop": drop[big].tolist(),
            "model_half_period": np.interp(amp[big], sim_amp[order], sim_half[order]).tolist() if len(order) else [],
            "model_drop": np.interp(amp[big], sim_amp[order], sim_drop[order]).tolist() if len(order) else [],
        })
    return out


@dataclass(frozen=True)
class Validation:
    """Every figure of a validation (see :func:`validate`)."""

    frame: list[dict]
    prediction: dict
    oscillation: list[dict]


def validate(segments: Sequence[LogSegment], robot: Robot) -> Validation:
    """All three comparisons of ``robot`` against ``segments``."""
    return Validation(frame_errors(segments, robot), prediction_errors(segments, robot), oscillation(segments, robot))
