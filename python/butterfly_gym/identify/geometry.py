"""The geometry stages of the identification: what the camera's frames of a ball alone tell, the
ball centre's distance from the axis matched to the plate's offset curve at the angle the camera
and the encoder give (no dynamics)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from functools import lru_cache

import numpy as np
from scipy.interpolate import BSpline

from butterfly_gym._native import Plate
from butterfly_gym.identify.fit import Estimate, fit
from butterfly_gym.plates import Fourier
from butterfly_gym.robot import Camera, Robot
from butterfly_gym.robot_logs import LogSegment

__all__ = ["MAX_HARMONICS", "GEOMETRY_STRIDE", "MAX_LATENCY", "WAIST_HALF_WIDTH", "WAIST_HARMONICS", "WAIST_SIZE",
           "MAX_WAIST_SIZE", "centre_distance_residuals", "identify_geometry", "identify_waist", "waist_outline", "camera_noise"]

#: Most outline harmonics the geometry stage corrects.
MAX_HARMONICS = 8
#: The geometry stages use every this many camera frames.
GEOMETRY_STRIDE = 3
#: Largest camera latency [s] the stages try.
MAX_LATENCY = 0.05
#: Half width [rad] of the waist the waist stage corrects, around ``varphi = 0``.
WAIST_HALF_WIDTH = 0.5
#: Highest harmonic the waist's correction is carried by in the outline's Fourier series (a
#: plate takes 64 coefficients of each, harmonics 0 to 63).
WAIST_HARMONICS = 63
#: The waist stage's B-spline coefficients by default, and the most it takes.
WAIST_SIZE = 10
MAX_WAIST_SIZE = 40
#: Offset [m] of the ball's centre that stands for a trial waist the ball does not fit.
UNFIT = 0.01
#: Polar angles [rad] the waist's correction is sampled at for its Fourier series.
_SAMPLES = 4096


def centre_distance_residuals(segments: Sequence[LogSegment], camera: Camera, plate: Plate, radius: float
                              ) -> list[np.ndarray]:
    """The camera's distance of the ball centre from the axis less the model's (``plate``, the
    ball's effective ``radius`` [m]) at the angle it shows [m], every :data:`GEOMETRY_STRIDE`
    frames, one block per second of each segment."""
    out = []
    for s in segments:
        _, varphi, rc = camera.ball_angle(s)
        varphi, rc = varphi[::GEOMETRY_STRIDE], rc[::GEOMETRY_STRIDE]
        predicted = np.array([plate.center_of_ball(plate.contact_angle(v, radius), radius)[0] for v in varphi])
        out.extend(np.array_split(rc - predicted, max(1, int(s.duration))))
    return out


def identify_geometry(segments: Sequence[LogSegment], robot: Robot, harmonics: int = 0) -> tuple[Robot, Estimate]:
    """The encoder's zero and the camera's latency from the camera's frames of the segments with a
    ball, and either (``harmonics`` 0) the ball's effective radius (as ``plate_distance``, the
    ball's radius kept) on the robot's outline, or corrections of the outline's first
    ``harmonics`` even cosine coefficients [m] (``cos[0]``, ``cos[2]``, ...) with the radius kept:
    the two are one offset of the ball's centre curve, which is all the camera sees."""
    with_ball = [s for s in segments if s.has_ball]
    if not with_ball:
        raise ValueError("identifying the geometry needs at least one log with the ball")
    if not isinstance(harmonics, int) or not 0 <= harmonics <= MAX_HARMONICS:
        raise ValueError(f"harmonics = {harmonics!r} is invalid: must be an integer in [0, {MAX_HARMONICS}]")
    rb = robot.params.ball_radius
    shape = [f"plate_cos{2 * k}" for k in range(harmonics)]
    names = ["encoder_offset", "latency", *(shape or ["effective_radius"])]

    def outline(x: np.ndarray) -> tuple[tuple[float, ...], float]:
        if not shape:
            return robot.plate_cos, float(x[2])
        cos = list(robot.plate_cos) + [0.0] * max(0, 2 * harmonics - 1 - len(robot.plate_cos))
        for k, dk in enumerate(x[2:]):
            cos[2 * k] += float(dk)
        return tuple(cos), robot.params.effective_radius

    def residuals(x: np.ndarray) -> list[np.ndarray]:
        camera = replace(robot.camera, encoder_offset=float(x[0]), latency=float(x[1]))
        cos, radius = outline(x)
        return centre_distance_residuals(with_ball, camera, replace(robot, plate_cos=cos).plate(), radius)

    c = robot.camera
    x0 = np.array([c.encoder_offset, c.latency, *([0.0] * harmonics or [robot.params.effective_radius])])
    scale = np.array([1e-3, 1e-3, *([1e-4] * harmonics or [1e-4])])
    lower = np.array([-0.5, -0.02, *([-5e-3] * harmonics or [0.2 * rb])])
    upper = np.array([0.5, MAX_LATENCY, *([5e-3] * harmonics or [0.999 * rb])])
    est = fit(residuals, names, x0, scale, lower, upper)
    cos, radius = outline(np.array(list(est.values.values())))
    params = robot.params.replace(plate_distance=2.0 * float(np.sqrt(rb**2 - radius**2)))
    camera = replace(c, encoder_offset=est.values["encoder_offset"], latency=est.values["latency"],
                     noise=camera_noise(with_ball), rate=float(np.median([s.report.camera_rate for s in with_ball])),
                     encoder_resolution=float(np.median([s.report.encoder_step for s in with_ball if s.report.encoder_step > 0]
                                                        or [0.0])))
    return replace(robot, params=params, plate_cos=cos, camera=camera,
                   uncertainty={**robot.uncertainty, **est.standard_errors}), est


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


@lru_cache(maxsize=4)
def _waist_basis(size: int) -> np.ndarray:
    """(samples, size) the waist's correction [m per m of coefficient] at :data:`_SAMPLES` polar
    angles from 0 to 2 pi: the cubic B-splines on ``size`` + 2 uniform knots across the waist but
    the two at each end, so that the correction and its slope vanish there (read-only: cached)."""
    h, degree = WAIST_HALF_WIDTH, 3
    inner = np.linspace(-h, h, size + 2)
    t = np.concatenate([[-h] * degree, inner, [h] * degree])
    count = len(t) - degree - 1
    phi = np.angle(np.exp(1j * np.linspace(0.0, 2.0 * np.pi, _SAMPLES, endpoint=False)))
    inside = np.abs(phi) < h
    basis = np.zeros((_SAMPLES, size))
    for j, i in enumerate(range(2, count - 2)):
        basis[inside, j] = BSpline(t, np.eye(count)[i], degree, extrapolate=False)(phi[inside])
    basis = np.nan_to_num(basis)
    basis.flags.writeable = False
    return basis


def waist_outline(robot: Robot, coefficients: np.ndarray) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The robot's outline (cosine, sine coefficients [m]) with a radial correction of the waist
    around ``varphi = 0`` (cubic B-spline ``coefficients`` [m], see :func:`identify_waist`),
    carried by the first :data:`WAIST_HARMONICS` harmonics."""
    spectrum = np.fft.rfft(_waist_basis(len(coefficients)) @ np.asarray(coefficients, dtype=float)) / _SAMPLES
    n = WAIST_HARMONICS + 1
    cos, sin = np.zeros(max(n, len(robot.plate_cos))), np.zeros(max(n, len(robot.plate_sin)))
    cos[:len(robot.plate_cos)] = robot.plate_cos
    sin[:len(robot.plate_sin)] = robot.plate_sin
    cos[:n] += 2.0 * spectrum.real[:n]
    cos[0] -= spectrum.real[0]
    sin[1:n] -= 2.0 * spectrum.imag[1:n]
    return tuple(map(float, cos)), tuple(map(float, sin))


def identify_waist(segments: Sequence[LogSegment], robot: Robot, size: int = WAIST_SIZE) -> tuple[Robot, Estimate]:
    """A local radial correction of the robot's outline in the waist the ball rests in (within
    :data:`WAIST_HALF_WIDTH` of ``varphi = 0``), from the camera's frames of the segments with a
    ball and the frame held still (there the latency does not move the angle the camera shows;
    the camera and the effective radius kept): ``size`` cubic B-spline coefficients [m]
    (``waist0``, ...), carried by :data:`WAIST_HARMONICS` harmonics of the outline. The camera
    traces the centre's path to its noise; the free oscillation's period rests on that shape at
    the tenth of a millimetre (docs/robot.md)."""
    if not isinstance(size, int) or isinstance(size, bool) or not 4 <= size <= MAX_WAIST_SIZE:
        raise ValueError(f"size = {size!r} is invalid: must be an integer in [4, {MAX_WAIST_SIZE}]")
    held = [s for s in segments if s.has_ball and s.frame_held]
    if not held:
        raise ValueError("identifying the waist needs at least one log with the ball and the frame held still")
    names = [f"waist{k}" for k in range(size)]
    radius = robot.params.effective_radius

    def residuals(x: np.ndarray) -> list[np.ndarray]:
        try:
            plate = Fourier(*waist_outline(robot, x))
            return centre_distance_residuals(held, robot.camera, plate, radius)
        except ValueError:
            # a trial outline the ball does not fit: as far from the frames as a residual goes
            return centre_distance_residuals(held, robot.camera, robot.plate(), radius + UNFIT)

    bound = np.full(size, 5e-3)
    est = fit(residuals, names, np.zeros(size), np.full(size, 1e-4), -bound, bound)
    cos, sin = waist_outline(robot, np.array(list(est.values.values())))
    return replace(robot, plate_cos=cos, plate_sin=sin, uncertainty={**robot.uncertainty, **est.standard_errors}), est
