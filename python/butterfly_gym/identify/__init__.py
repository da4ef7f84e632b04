"""Identification of a real robot from its logs, by least squares through the simulator itself.

Three stages, each over many short windows of the logs (docs/robot.md):

1. the frame (:data:`FRAME_FIELDS`) from logs without the ball: each window replayed from the
   encoder's angle and rate at its start under the logged torques, the encoder's angle matched;
2. the geometry (the ball's effective radius, the encoder's zero, the camera's latency) from the
   camera's frames of logs with the ball: the ball centre's distance from the axis matched to the
   plate's offset curve at the angle the camera and the encoder give;
3. the ball's dynamics (:data:`BALL_FIELDS`, the camera's tilt) from logs with the ball: each window
   replayed from the state the encoder and camera give at its start, the camera's frames matched.

Each estimate comes with a standard error from the sandwich (cluster-robust) covariance of its
fit, the windows as clusters: residuals inside one window are correlated, across windows not.
``python -m butterfly_gym.identify LOG... --out robot.json`` runs all three.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares

from butterfly_gym._native import Simulator
from butterfly_gym.replay import BALL_FIT_HALF_WIDTH, frame_simulator, replay
from butterfly_gym.robot import Robot
from butterfly_gym.robot_logs import LogSegment

__all__ = ["FRAME_FIELDS", "BALL_FIELDS", "Estimate", "frame_windows", "ball_windows", "identify", "identify_frame",
           "identify_geometry", "identify_ball", "camera_noise", "ball_residual"]

#: The frame's parameters identified, with the scale of each [its unit] (the fit's unit step).
FRAME_FIELDS = {"frame_inertia": 1e-4, "frame_coulomb": 1e-3, "frame_torque_bias": 1e-3, "frame_viscous": 1e-5}
#: The ball's parameters identified, with their scales, besides the camera's tilt.
BALL_FIELDS = {"ball_inertia": 1e-7, "rolling_resistance": 1e-5, "rolling_damping": 1e-8}
#: Window length and spacing [s] of the frame stage on logs that run longer than a window.
FRAME_WINDOW = (0.5, 2.0)
#: Window length and spacing [s] of the ball stage.
BALL_WINDOW = (0.6, 0.8)
#: Weight [m/rad] of the encoder's angle beside the camera's position in the ball stage.
ENCODER_WEIGHT = 0.05
#: The geometry stage uses every this many camera frames.
GEOMETRY_STRIDE = 3
#: Residual [m or rad] of a window whose replay failed (the ball refused or lost).
FAILED = 1.0


@dataclass(frozen=True)
class Estimate:
    """Identified values and their standard errors by name (SI), and the fit's RMS residual
    [rad in the frame stage, m in the others] over its windows."""

    values: dict[str, float]
    standard_errors: dict[str, float]
    rms: float
    windows: int


def frame_windows(segment: LogSegment) -> list[tuple[int, int]]:
    """Row ranges of the frame stage: a short segment whole, a long one in windows."""
    length, spacing = FRAME_WINDOW
    if segment.duration <= 2.0 * length:
        return [(0, len(segment.time))]
    return _windows(segment, length, spacing)


def ball_windows(segment: LogSegment) -> list[tuple[int, int]]:
    """Row ranges of the ball stage, from the end of the camera's backlog on."""
    return _windows(segment, *BALL_WINDOW, first=segment.camera_start + BALL_FIT_HALF_WIDTH)


def _windows(segment: LogSegment, length: float, spacing: float, first: float = 0.1) -> list[tuple[int, int]]:
    t = segment.time
    starts = np.arange(first, t[-1] - length - 0.1, spacing)
    return [(int(np.searchsorted(t, s)), int(np.searchsorted(t, s + length))) for s in starts]


def _fit(residuals: Callable[[np.ndarray], list[np.ndarray]], names: Sequence[str], x0: np.ndarray, scale: np.ndarray,
         lower: np.ndarray, upper: np.ndarray) -> Estimate:
    """Least squares in scaled units; the sandwich covariance with the windows as clusters."""

    def stacked(z: np.ndarray) -> np.ndarray:
        return np.concatenate(residuals(z * scale))

    z0 = np.clip(x0 / scale, lower / scale, upper / scale)
    sol = least_squares(stacked, z0, bounds=(lower / scale, upper / scale), x_scale=1.0, diff_step=1e-4)
    blocks = [len(r) for r in residuals(sol.x * scale)]
    jac, res = sol.jac, sol.fun
    bread = np.linalg.pinv(jac.T @ jac)
    meat = np.zeros_like(bread)
    at = 0
    for n in blocks:
        g = jac[at:at + n].T @ res[at:at + n]
        meat += np.outer(g, g)
        at += n
    w, p = len(blocks), len(names)
    cov = bread @ meat @ bread * (w / max(w - p, 1))
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None)) * scale
    values = sol.x * scale
    return Estimate(dict(zip(names, map(float, values))), dict(zip(names, map(float, se))),
                    float(np.sqrt(np.mean(res**2))), w)


def identify_frame(segments: Sequence[LogSegment], robot: Robot) -> tuple[Robot, Estimate]:
    """The frame's parameters from the segments without a ball."""
    frame_only = [s for s in segments if not s.has_ball]
    if not frame_only:
        raise ValueError("identifying the frame needs at least one log without the ball")
    jobs = [(s, w) for s in frame_only for w in frame_windows(s)]
    names = list(FRAME_FIELDS)

    def residuals(x: np.ndarray) -> list[np.ndarray]:
        sim = frame_simulator(robot.params.replace(**dict(zip(names, map(float, x)))))
        out = []
        for s, (lo, hi) in jobs:
            run = replay(sim, s, robot, lo, hi)
            theta = robot.camera.frame_angle(s.theta[lo:hi])
            out.append(np.nan_to_num(run.q[:, 0] - theta, nan=FAILED))
        return out

    p = robot.params
    x0 = np.array([p.frame_inertia, p.frame_coulomb, p.frame_torque_bias, p.frame_viscous])
    scale = np.array(list(FRAME_FIELDS.values()))
    est = _fit(residuals, names, x0, scale, np.array([1e-5, 0.0, -0.05, 0.0]), np.array([1e-1, 0.05, 0.05, 1e-2]))
    return _with(robot, est), est


def identify_geometry(segments: Sequence[LogSegment], robot: Robot) -> tuple[Robot, Estimate]:
    """The ball's effective radius (as ``plate_distance``, the ball's radius kept), the encoder's
    zero and the camera's latency, from the camera's frames of the segments with a ball."""
    with_ball = [s for s in segments if s.has_ball]
    if not with_ball:
        raise ValueError("identifying the geometry needs at least one log with the ball")
    plate, rb = robot.plate(), robot.params.ball_radius
    names = ["effective_radius", "encoder_offset", "latency"]

    def residuals(x: np.ndarray) -> list[np.ndarray]:
        radius, offset, latency = map(float, x)
        camera = replace(robot.camera, encoder_offset=offset, latency=latency)
        out = []
        for s in with_ball:
            _, varphi, rc = camera.ball_angle(s)
            varphi, rc = varphi[::GEOMETRY_STRIDE], rc[::GEOMETRY_STRIDE]
            predicted = np.array([plate.center_of_ball(plate.contact_angle(v, radius), radius)[0] for v in varphi])
            # one cluster per second of camera frames
            out.extend(np.array_split(rc - predicted, max(1, int(s.duration))))
        return out

    c = robot.camera
    x0 = np.array([robot.params.effective_radius, c.encoder_offset, c.latency])
    scale = np.array([1e-4, 1e-3, 1e-3])
    est = _fit(residuals, names, x0, scale, np.array([0.2 * rb, -0.5, -0.05]), np.array([0.999 * rb, 0.5, 0.1]))
    radius = est.values["effective_radius"]
    params = robot.params.replace(plate_distance=2.0 * float(np.sqrt(rb**2 - radius**2)))
    noise = camera_noise(with_ball)
    camera = replace(c, encoder_offset=est.values["encoder_offset"], latency=est.values["latency"], noise=noise,
                     rate=float(np.median([s.report.camera_rate for s in with_ball])))
    return replace(robot, params=params, camera=camera, uncertainty={**robot.uncertainty, **est.standard_errors}), est


def camera_noise(segments: Sequence[LogSegment]) -> float:
    """The camera's noise per axis [m]: the spread of second differences of consecutive frames
    (the motion's own part is far smaller at the camera's rate), over sqrt(6)."""
    diffs = []
    for s in segments:
        _, xy = s.camera()
        diffs.append((xy[2:] - 2.0 * xy[1:-1] + xy[:-2]).ravel())
    d = np.concatenate(diffs)
    # the median absolute deviation, robust to the frames the motion or a glitch moves far
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / np.sqrt(6.0))


def identify_ball(segments: Sequence[LogSegment], robot: Robot) -> tuple[Robot, Estimate]:
    """The ball's rolling inertia and resistance and the camera's tilt from the segments with a ball."""
    with_ball = [s for s in segments if s.has_ball]
    if not with_ball:
        raise ValueError("identifying the ball needs at least one log with the ball")
    jobs = [(s, w) for s in with_ball for w in ball_windows(s)]
    names = [*BALL_FIELDS, "tilt"]

    def residuals(x: np.ndarray) -> list[np.ndarray]:
        fields = dict(zip(BALL_FIELDS, map(float, x[:-1])))
        trial = replace(robot, params=robot.params.replace(**fields), camera=replace(robot.camera, tilt=float(x[-1])))
        sim = Simulator(trial.params, trial.plate())
        return [ball_residual(sim, s, trial, lo, hi) for s, (lo, hi) in jobs]

    p = robot.params
    x0 = np.array([p.ball_inertia, p.rolling_resistance, p.rolling_damping, robot.camera.tilt])
    scale = np.array([*BALL_FIELDS.values(), 1e-3])
    est = _fit(residuals, names, x0, scale, np.array([0.2 * p.ball_inertia, 0.0, 0.0, -0.3]),
               np.array([5.0 * p.ball_inertia, 2e-3, 1e-5, 0.3]))
    return _with(robot, est), est


def ball_residual(sim: Simulator, segment: LogSegment, robot: Robot, lo: int, hi: int) -> np.ndarray:
    """Residuals [m] of one window's replay: the camera's frames inside it (both axes) and the
    encoder's angle at each row (times :data:`ENCODER_WEIGHT`)."""
    run = replay(sim, segment, robot, lo, hi)
    shown, _, _ = robot.camera.ball_angle(segment)
    t, xy = segment.camera()
    inside = (shown >= run.time[0]) & (shown <= run.time[-1])
    q = np.column_stack([np.interp(shown[inside], run.time, run.q[:, k]) for k in range(4)])
    predicted = robot.camera.to_camera(q[:, 1], q[:, 2], q[:, 0])
    ball = (predicted - xy[inside]).ravel()
    frame = ENCODER_WEIGHT * (run.q[:, 0] - robot.camera.frame_angle(segment.theta[lo:hi]))
    return np.nan_to_num(np.concatenate([ball, frame]), nan=FAILED)


def _with(robot: Robot, est: Estimate) -> Robot:
    fields = {k: v for k, v in est.values.items() if k in FRAME_FIELDS or k in BALL_FIELDS}
    camera = replace(robot.camera, tilt=est.values["tilt"]) if "tilt" in est.values else robot.camera
    return replace(robot, params=robot.params.replace(**fields), camera=camera,
                   uncertainty={**robot.uncertainty, **est.standard_errors})


def identify(segments: Sequence[LogSegment], robot: Robot | None = None) -> tuple[Robot, dict[str, Estimate]]:
    """All three stages on ``segments`` from ``robot`` (default: the default parameters on the
    measured outline); the stages whose logs are missing are skipped."""
    robot = robot or Robot()
    estimates = {}
    if any(not s.has_ball for s in segments):
        robot, estimates["frame"] = identify_frame(segments, robot)
    if any(s.has_ball for s in segments):
        robot, estimates["geometry"] = identify_geometry(segments, robot)
        robot, estimates["ball"] = identify_ball(segments, robot)
    names = tuple(dict.fromkeys(s.name.split("#")[0] for s in segments))
    return replace(robot, logs=names), estimates



