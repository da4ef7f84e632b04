"""A robot's parameters judged against its logs (docs/robot.md):

- frame step responses: the RMS error of the frame's rate, each run without the ball replayed from
  its start (long runs in windows of :data:`FRAME_HORIZON`);
- short-horizon prediction: from the state the log gives every :data:`PREDICTION_SPACING` s, the
  logged torques replayed, the errors of the ball's position, ``varphi`` and ``theta`` at each of
  :data:`HORIZONS`, beside a constant-velocity extrapolation from the same fits (both start from
  the same measured point: the model's path of the ball is moved to the camera's fitted start);
- the free oscillation of a ball with the frame held: half periods and amplitude drops of the log
  and of one replay of the whole log from its start, compared at the log's amplitudes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from butterfly_gym._native import Simulator
from butterfly_gym.replay import BALL_FIT_HALF_WIDTH, FRAME_FIT_HALF_WIDTH, Engine, frame_simulator, local_fit, replay
from butterfly_gym.robot import Robot
from butterfly_gym.robot_logs import LogSegment

__all__ = ["HORIZONS", "frame_errors", "prediction_errors", "oscillation", "validate", "log_rate", "logged_gait"]

#: Prediction horizons [s].
HORIZONS = (0.05, 0.1, 0.2, 0.5)
#: Spacing [s] of the prediction windows' starts.
PREDICTION_SPACING = 0.25
#: Window [s] of the rate comparison on long runs without the ball.
FRAME_HORIZON = 0.5
#: Half width [s] of the quadratic fit that locates a turning point.
EXTREMUM_HALF_WIDTH = 0.04
#: Turning points closer than this [rad] to the last one are noise, not a swing.
MIN_SWING = 0.02


def log_rate(t: np.ndarray, y: np.ndarray, half_width: float) -> np.ndarray:
    """The rate of ``y`` at each time of ``t`` by local quadratic fits (see :func:`local_fit`)."""
    return np.array([local_fit(t, y, t0, half_width)[1] for t0 in t])


def logged_gait(segments: Sequence[LogSegment], robot: Robot) -> dict[str, np.ndarray]:
    """The gait a log shows, at each camera frame of the segments with a ball: the ``time`` it
    shows [s] (of its segment's clock), ``varphi`` [rad] (the ball's angle in the plate frame, mod
    2 pi), its rate ``varphi_rate`` [rad/s] (local quadratic fits over
    :data:`BALL_FIT_HALF_WIDTH`) and the ``torque`` [N m] logged at that time (frames that show
    a time before the log's first row are left out). A ball rolling backward (varphi falling on the whole) is mirrored, so that
    gaits in either direction compare: varphi, its rate and the torque change sign."""
    parts: dict[str, list[np.ndarray]] = {"time": [], "varphi": [], "varphi_rate": [], "torque": []}
    for s in segments:
        if not s.has_ball or len(s.camera()[0]) < 5:
            continue
        shown, varphi, _ = robot.camera.ball_angle(s)
        rate = log_rate(shown, varphi, BALL_FIT_HALF_WIDTH)
        sign = 1.0 if varphi[-1] >= varphi[0] else -1.0
        # frames showing a time before the log's first row have no torque logged
        logged = shown >= s.time[0]
        shown, varphi, rate = shown[logged], varphi[logged], rate[logged]
        torque = s.torque[np.searchsorted(s.time, shown, side="right") - 1]
        parts["time"].append(shown)
        parts["varphi"].append(np.mod(sign * varphi, 2.0 * np.pi))
        parts["varphi_rate"].append(sign * rate)
        parts["torque"].append(sign * torque)
    return {k: np.concatenate(v) if v else np.zeros(0) for k, v in parts.items()}


def frame_errors(segments: Sequence[LogSegment], robot: Robot, engine: Engine = Simulator) -> list[dict]:
    """Per run without the ball: its median torque [N m] and the RMS error of the frame's rate [rad/s]."""
    sim = frame_simulator(robot.params, engine)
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


def prediction_errors(segments: Sequence[LogSegment], robot: Robot, engine: Engine = Simulator) -> dict:
    """Errors at each horizon of the model and of constant velocity, per segment with a ball and
    over all of them (``"all"``): ``{log: {"model"|"constant_velocity": {quantity: {horizon:
    [errors]}}}}`` with the ball's position [m], ``varphi`` and ``theta`` [rad]."""
    sim = engine(robot.params, robot.plate())
    cam = robot.camera
    keys = ("position", "varphi", "theta")

    def table() -> dict:
        return {who: {k: {h: [] for h in HORIZONS} for k in keys} for who in ("model", "constant_velocity")}

    everything = table()
    by_log = {"all": everything}
    for s in segments:
        if not s.has_ball:
            continue
        out = by_log[s.name] = table()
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
            # the model's path anchored where the camera's fit puts the ball at the start, as
            # constant velocity is: both predict the motion from the same measured point
            origin = cam.to_camera(run.q[:1, 1], run.q[:1, 2], run.q[:1, 0])[0]
            for h in HORIZONS:
                k = int(np.argmin(np.abs(shown - (start + h))))
                at = shown[k]
                q = np.array([np.interp(at, run.time, run.q[:, j]) for j in range(4)])
                model_xy = p0 + cam.to_camera(q[1:2], q[2:3], q[0:1])[0] - origin
                theta_at = np.interp(at, s.time, theta_log)
                errors = {
                    "model": (np.hypot(*(model_xy - xy[k])), abs(q[2] - varphi[k]), abs(q[0] - theta_at)),
                    "constant_velocity": (np.hypot(*(p0 + v0 * (at - start) - xy[k])),
                                          abs(phi0 + phi_rate * (at - start) - varphi[k]),
                                          abs(th0 + th_rate * (at - start) - theta_at)),
                }
                for who, values in errors.items():
                    for key, value in zip(keys, values):
                        for into in (out, everything):
                            into[who][key][h].append(float(np.nan_to_num(value, nan=np.inf)))
    return by_log


def extrema(t: np.ndarray, y: np.ndarray, half_width: float = EXTREMUM_HALF_WIDTH) -> tuple[np.ndarray, np.ndarray]:
    """Times [s] and values of the turning points of an oscillation sampled at ``t``: each sign
    change of the sampled differences refined by the vertex of a local quadratic fit."""
    d = np.diff(y)
    turns = np.flatnonzero(np.sign(d[1:]) * np.sign(d[:-1]) < 0) + 1
    times, values = [], []
    for i in turns:
        near = np.abs(t - t[i]) <= half_width
        if near.sum() < 5:
            continue
        c2, c1, c0 = np.polyfit(t[near] - t[i], y[near], 2)
        if c2 == 0.0 or abs(c1 / (2 * c2)) > half_width:
            continue
        dt = -c1 / (2 * c2)
        times.append(t[i] + dt)
        values.append(c0 + c1 * dt + c2 * dt * dt)
    times, values = np.array(times), np.array(values)
    # keep alternating turning points a swing apart (noise turns in between are dropped)
    keep = [0] if len(times) else []
    for k in range(1, len(times)):
        if abs(values[k] - values[keep[-1]]) > MIN_SWING and times[k] - times[keep[-1]] > 2 * half_width:
            keep.append(k)
    return times[keep], values[keep]


def _model_half_cycle(sim: Any, theta: float, start: float, limit: float) -> tuple[float, float]:
    """From rest at ``varphi = start`` with the frame at ``theta`` (torque 0), the time [s] to the
    next turning point and its ``varphi`` [rad] (NaN if none within ``limit`` s)."""
    sim.set_state(*sim.rest_state(start, theta))
    dt, t = 1e-3, [0.0]
    y = [start]
    while t[-1] < limit:
        sim.step(0.0, dt)
        t.append(t[-1] + dt)
        y.append(float(sim.state()[0][2]))
        if len(y) > 20 and (y[-1] - y[-2]) * (y[-2] - y[-3]) < 0:
            te, ye = extrema(np.array(t), np.array(y))
            later = te > 0.05
            if later.any():
                return float(te[later][0]), float(ye[later][0])
    return float("nan"), float("nan")


def oscillation(segments: Sequence[LogSegment], robot: Robot, engine: Engine = Simulator) -> list[dict]:
    """Per segment with a ball and the frame held: each half cycle of the log (its start's distance
    from the centre, its half period, the distance it loses) beside the model's, started at rest
    at the same turning point. The centre is the mean of the midpoints of successive turning points."""
    sim = engine(robot.params, robot.plate())
    out = []
    for s in segments:
        if not s.has_ball or not s.frame_held:
            continue
        shown, varphi, _ = robot.camera.ball_angle(s)
        te, ye = extrema(shown, varphi)
        if len(te) < 3:
            continue
        centre = float(np.mean(0.5 * (ye[1:] + ye[:-1])))
        theta = float(robot.camera.frame_angle(s.theta[0]))
        rows = []
        for k in range(len(te) - 1):
            amplitude = abs(ye[k] - centre)
            if amplitude < MIN_SWING:
                continue
            half, end = _model_half_cycle(sim, theta, float(ye[k]), 3.0 * (te[k + 1] - te[k]))
            rows.append({"amplitude": amplitude, "half_period": float(te[k + 1] - te[k]), "model_half_period": half,
                         "drop": amplitude - abs(ye[k + 1] - centre), "model_drop": amplitude - abs(end - centre)})
        out.append({"log": s.name, "centre": centre, "half_cycles": rows})
    return out


@dataclass(frozen=True)
class Validation:
    """Every figure of a validation (see :func:`validate`)."""

    frame: list[dict]
    prediction: dict
    oscillation: list[dict]


def validate(segments: Sequence[LogSegment], robot: Robot, engine: Engine = Simulator) -> Validation:
    """All three comparisons of ``robot``, simulated by ``engine``, against ``segments``."""
    return Validation(frame_errors(segments, robot, engine), prediction_errors(segments, robot, engine),
                      oscillation(segments, robot, engine))
