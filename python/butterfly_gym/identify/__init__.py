"""Identification of a real robot from its logs, by least squares through the simulator itself.

Three stages, each over many short windows of the logs (docs/robot.md):

1. the frame (:data:`FRAME_FIELDS`) from logs without the ball: each window replayed from the
   encoder's angle and rate at its start under the logged torques, the encoder's angle matched;
2. the geometry (the ball's effective radius, the encoder's zero, the camera's latency) from the
   camera's frames of logs with the ball: the ball centre's distance from the axis matched to the
   plate's offset curve at the angle the camera and the encoder give;
3. the ball's dynamics (:data:`BALL_FIELDS`, the camera's tilt) from logs with the ball: each window
   replayed from the state the encoder and camera give at its start, the camera's frames matched.

Between the second and the third, on request, a local correction of the waist's shape
(:func:`identify_waist`, from the same frames as the geometry).

Each estimate comes with a standard error from the sandwich (cluster-robust) covariance of its
fit, the windows as clusters: residuals inside one window are correlated, across windows not.
``python -m butterfly_gym.identify LOG... --out robot.json`` runs all three (``--waist`` the
waist's correction as well).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from butterfly_gym._native import Simulator
from butterfly_gym.identify.fit import Estimate, fit
from butterfly_gym.identify.geometry import MAX_LATENCY, camera_noise, identify_geometry, identify_waist
from butterfly_gym.replay import BALL_FIT_HALF_WIDTH, frame_simulator, replay
from butterfly_gym.robot import Robot
from butterfly_gym.robot_logs import LogSegment

__all__ = ["FRAME_FIELDS", "BALL_FIELDS", "BALL_DEFAULT", "OUTLINE_HARMONICS", "Estimate", "frame_windows", "ball_windows",
           "identify", "identify_frame", "identify_geometry", "identify_waist", "identify_ball", "camera_noise", "ball_residual"]

#: The frame's parameters identified, with the scale of each [its unit] (the fit's unit step).
FRAME_FIELDS = {"frame_inertia": 1e-4, "frame_coulomb": 1e-3, "frame_torque_bias": 1e-3, "frame_viscous": 1e-5}
#: Residual [m] beyond which the ball stage's loss grows linearly, not quadratically: windows
#: the model misses by centimetres (docs/robot.md) weigh as much as a few good ones.
BALL_ROBUST_SCALE = 2e-3
#: What the ball stage can identify: (scale, lowest, highest) of each, in its unit. The bounds
#: are a real robot's: a rolling resistance's lever arm below 2% of the ball's radius, a camera
#: levelled within 0.05 rad (a log of the ball under a controller alone trades the two against
#: the model's own errors, docs/robot.md).
BALL_FIELDS = {
    "ball_mass": (1e-4, 1e-4, 2e-2),
    "ball_inertia": (1e-7, 1e-8, 5e-6),
    "rolling_resistance": (1e-5, 0.0, 2e-4),
    "rolling_damping": (1e-8, 0.0, 1e-5),
    "friction_static": (1e-2, 0.05, 2.0),
    "friction_kinetic": (1e-2, 0.05, 2.0),
    "tilt": (1e-3, -0.05, 0.05),
    "latency": (1e-3, 0.0, MAX_LATENCY),
}
#: The fields of :data:`BALL_FIELDS` that are the camera's.
CAMERA_FIELDS = ("tilt", "latency")
#: What the ball stage identifies by default.
BALL_DEFAULT = ("ball_mass", "ball_inertia", "rolling_resistance", "rolling_damping", "tilt", "latency")
#: Window length and spacing [s] of the frame stage on logs that run longer than a window.
FRAME_WINDOW = (0.5, 2.0)
#: Window length and spacing [s] of the ball stage.
BALL_WINDOW = (0.6, 0.8)
#: Weight [m/rad] of the encoder's angle beside the camera's position in the ball stage.
ENCODER_WEIGHT = 0.05
#: Outline harmonics :func:`identify` corrects after the effective radius.
OUTLINE_HARMONICS = 5
#: Residual [m or rad] of a window whose replay failed (the ball refused or lost).
FAILED = 1.0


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
    est = fit(residuals, names, x0, scale, np.array([1e-5, 0.0, -0.05, 0.0]), np.array([1e-1, 0.05, 0.05, 1e-2]))
    return _with(robot, est), est


def identify_ball(segments: Sequence[LogSegment], robot: Robot, fields: Sequence[str] = BALL_DEFAULT
                  ) -> tuple[Robot, Estimate]:
    """The ball's parameters and the camera's (``fields``, of :data:`BALL_FIELDS`) from the
    segments with a ball."""
    with_ball = [s for s in segments if s.has_ball]
    if not with_ball:
        raise ValueError("identifying the ball needs at least one log with the ball")
    unknown = set(fields) - set(BALL_FIELDS)
    if unknown:
        raise ValueError(f"fields {sorted(unknown)} cannot be identified by the ball stage; it knows {list(BALL_FIELDS)}")
    jobs = [(s, w) for s in with_ball for w in ball_windows(s)]
    names = list(fields)

    weights = np.ones(len(jobs))

    def residuals(x: np.ndarray) -> list[np.ndarray]:
        trial = _with_values(robot, dict(zip(names, map(float, x))))
        sim = Simulator(trial.params, trial.plate())
        return [w * ball_residual(sim, s, trial, lo, hi) for w, (s, (lo, hi)) in zip(weights, jobs)]

    x0 = np.array([_value(robot, n) for n in names])
    scale, lower, upper = (np.array([BALL_FIELDS[n][k] for n in names]) for k in range(3))
    est = fit(residuals, names, x0, scale, lower, upper, robust_scale=BALL_ROBUST_SCALE)
    if len({id(s) for s, _ in jobs}) > 1:
        # weighted by each log's fit: the logs the model misses by centimetres (a ball under a
        # controller, docs/robot.md) cannot outweigh the parameters a log it fits tells
        first = np.array([est.values[n] for n in names])
        weights[:] = _log_weights([s for s, _ in jobs], residuals(first))
        est = fit(residuals, names, first, scale, lower, upper, robust_scale=BALL_ROBUST_SCALE)
    return _with(robot, est), est


def _log_weights(logs: Sequence[LogSegment], blocks: Sequence[np.ndarray]) -> np.ndarray:
    """Each window's weight: the RMS residual over every window over that of its own log's."""
    own: dict[int, list[np.ndarray]] = {}
    for log, block in zip(logs, blocks):
        own.setdefault(id(log), []).append(block)
    rms = {key: np.sqrt(np.mean(np.concatenate(b) ** 2)) for key, b in own.items()}
    pooled = np.sqrt(np.mean(np.concatenate(blocks) ** 2))
    return np.array([pooled / rms[id(log)] for log in logs])


def _value(robot: Robot, name: str) -> float:
    return float(getattr(robot.camera, name) if name in CAMERA_FIELDS else getattr(robot.params, name))


def _with_values(robot: Robot, values: dict[str, float]) -> Robot:
    """``robot`` with parameter and camera values by name (kinetic friction kept within static)."""
    camera = {k: v for k, v in values.items() if k in CAMERA_FIELDS}
    params = {k: v for k, v in values.items() if k not in CAMERA_FIELDS}
    if "friction_kinetic" in params or "friction_static" in params:
        static = params.get("friction_static", robot.params.friction_static)
        params["friction_kinetic"] = min(params.get("friction_kinetic", robot.params.friction_kinetic), static)
    return replace(robot, params=robot.params.replace(**params), camera=replace(robot.camera, **camera))


def ball_residual(sim: Simulator, segment: LogSegment, robot: Robot, lo: int, hi: int) -> np.ndarray:
    """Residuals [m] of one window's replay: the camera's frames inside it (both axes) and the
    encoder's angle at each row (times :data:`ENCODER_WEIGHT`)."""
    run = replay(sim, segment, robot, lo, hi)
    shown, _, _ = robot.camera.ball_angle(segment)
    t, xy = segment.camera()
    # frames chosen by their rows' times, the same whatever the latency tried
    inside = (t >= run.time[0] + MAX_LATENCY) & (t <= run.time[-1])
    q = np.column_stack([np.interp(shown[inside], run.time, run.q[:, k]) for k in range(4)])
    predicted = robot.camera.to_camera(q[:, 1], q[:, 2], q[:, 0])
    ball = (predicted - xy[inside]).ravel()
    frame = ENCODER_WEIGHT * (run.q[:, 0] - robot.camera.frame_angle(segment.theta[lo:hi]))
    return np.nan_to_num(np.concatenate([ball, frame]), nan=FAILED)


def _with(robot: Robot, est: Estimate) -> Robot:
    return replace(_with_values(robot, est.values), uncertainty={**robot.uncertainty, **est.standard_errors})


def identify(segments: Sequence[LogSegment], robot: Robot | None = None, ball_fields: Sequence[str] = BALL_DEFAULT,
             waist: int = 0) -> tuple[Robot, dict[str, Estimate]]:
    """All three stages on ``segments`` from ``robot`` (default: the default parameters on the
    measured outline), the ball stage fitting ``ball_fields``, with the waist's correction of
    ``waist`` coefficients before it (0: none); the stages whose logs are missing are skipped."""
    robot = robot or Robot()
    estimates = {}
    if any(not s.has_ball for s in segments):
        robot, estimates["frame"] = identify_frame(segments, robot)
    if any(s.has_ball for s in segments):
        robot, estimates["geometry"] = identify_geometry(segments, robot)
        robot, estimates["outline"] = identify_geometry(segments, robot, OUTLINE_HARMONICS)
        if waist:
            robot, estimates["waist"] = identify_waist(segments, robot, waist)
        robot, estimates["ball"] = identify_ball(segments, robot, ball_fields)
    names = tuple(dict.fromkeys(s.name.split("#")[0] for s in segments))
    return replace(robot, logs=names), estimates
