"""The state from what the robot measures: an extended Kalman filter on the rolling ball.

:class:`RollingEstimator` reads the sensor observation of ``ButterflyRoll-v0``
(``observation_mode="sensors"``: the encoder's frame angle, the camera's late frames of the ball)
and estimates ``x = (theta, varphi, theta', varphi', theta'')``, the ball rolling without slip on
the plate. The frame is modelled by its kinematics, its acceleration a random walk the encoder
pins down; the ball by the simulator itself on the robot it is given, the frame driven along
that motion (``frame_drive="velocity"``: constant acceleration over an interval). So the ball's
model needs only the ball, the plate and the rolling resistance: the frame's inertia, bearing
friction and torque limit, which a robot distribution varies most and the torque would need,
do not enter. The Jacobian is taken by finite differences once per control step.

A camera frame shows the ball ``camera_latency`` before it arrived: the filter keeps the last
steps and, at each new frame, goes back to the step before the time the frame shows, predicts to
that time, updates, and predicts forward again through the encoder readings since (the exact
delayed update, not an extrapolation of the measurement).

With ``latency_spread`` the camera's latency is estimated as the episode goes, from the
camera's geometry alone: the ball's centre sits on the plate's offset curve, ``R_c(varphi)``, so
a frame's distance from the axis against ``R_c`` at the encoder's angle of the time the frame
shows tells that time (a scalar Kalman filter on the latency, prior ``camera_latency`` with
standard deviation ``latency_spread``; each frame weighs ``(dR_c/dvarphi theta')^2`` over the
camera's noise plus :data:`OUTLINE_ERROR`). While the frame turns a frame pins the latency to
about a millisecond; with the frame still it tells nothing.

Measurements: the encoder's angle (noise of a uniform quantization step, ``res^2 / 12``) and the
ball's inertial angle ``varphi - theta`` from the frame's position (noise ``camera_noise / R_c``).
Process noise: a white jerk of the frame and a white acceleration of the ball, ``process_noise``
[rad/s^3, rad/s^2], for what the model does not know (slips, impacts, a drawn ball and plate).
The defaults were chosen on validation seeds (``python train/estimator.py --validate``,
docs/sensors.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from butterfly_gym import checks
from butterfly_gym._native import AGE_SCALE, CAMERA_SCALE, SENSORS_LIMITS, TASK_DEFAULTS, Params, Plate, SimulationError, Simulator
from butterfly_gym.robot import Robot, as_robot

__all__ = ["RollingEstimator", "PROCESS_NOISE", "OUTLINE_ERROR", "distribution_settings"]

#: Default process noise: the frame's white jerk [rad/s^3] and the ball's white acceleration [rad/s^2].
PROCESS_NOISE = (30.0, 0.25)
#: [m] Standard deviation of the nominal outline's offset curve against a robot's, in the
#: latency's measurement: a first choice below the peak of the outline deviation the robot
#: distribution draws (``randomization.ROBOT_RANGES["outline_deviation"]``), not tuned.
OUTLINE_ERROR = 3e-4
#: Innovations beyond this many standard deviations leave the latency alone (the ball off the
#: plate, slipping or at an impact).
LATENCY_GATE = 4.0
#: Finite-difference steps of the Jacobian: angles [rad], rates [rad/s], acceleration [rad/s^2].
_STEPS = np.array([1e-6, 1e-6, 1e-4, 1e-4, 1e-2])
_DIM = 5


def distribution_settings(env: Any, ranges: dict[str, Any] | None = None) -> dict[str, float]:
    """Estimator settings for a robot distribution's sensors when none is told: the camera's
    latency learned, from a prior at the distribution's mean latency with its standard
    deviation, and the camera's noise at the distribution's root mean square. ``env``: an env
    (wrapped or not) or its ``RollConfig``, for the nominal camera; ``ranges``: the camera's
    factor ranges (default :data:`butterfly_gym.randomization.ROBOT_RANGES`), drawn uniformly."""
    from butterfly_gym.randomization import ROBOT_RANGES

    config = getattr(getattr(env, "unwrapped", env), "config", env)
    ranges = {**ROBOT_RANGES, **(ranges or {})}
    lo, hi = ranges["camera_latency"]
    noise_lo, noise_hi = ranges["camera_noise"]
    rms = np.sqrt((noise_lo**2 + noise_lo * noise_hi + noise_hi**2) / 3.0)
    # a range of one value still leaves the latency learnable (latency_spread must be > 0)
    spread = max((hi - lo) / np.sqrt(12.0), 1e-3)
    return {"camera_latency": 0.5 * (lo + hi) * config.camera_latency, "latency_spread": spread * config.camera_latency,
            "camera_noise": float(rms) * config.camera_noise}


def _wrap(angle: float) -> float:
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


@dataclass
class _Record:
    """One control step of the filter: the posterior at its start, the camera measurements
    inside it, the encoder's reading at its end and the step's Jacobian (taken once, at the
    first posterior)."""

    time: float
    x: np.ndarray
    p: np.ndarray
    frames: list[tuple[float, float, float]] = field(default_factory=list)
    encoder: float | None = None
    jacobian: np.ndarray | None = None


class RollingEstimator:
    """An extended Kalman filter on the rolling model for the sensor observation (module docstring).

    ``RollingEstimator(params, plate)`` models that robot's ball and plate (default: the default
    robot, ``Params()`` on the nominal plate), :meth:`for_robot` a :class:`butterfly_gym.robot.Robot`
    (its sensors with it), :meth:`for_env` the nominal robot of an env (the robot it was given,
    not an episode's draw of a distribution). The settings are the env's: ``control_period`` [s],
    ``camera_latency`` [s], ``camera_noise`` [m], ``encoder_resolution`` [rad] (defaults
    ``butterfly_gym.TASK_DEFAULTS``); ``process_noise`` and ``latency_spread`` [s] (default
    ``None``: the latency as given) as the module docstring says. Use::

        estimator.reset(obs)             # after env.reset
        q, qd = estimator.update(obs)    # after each env.step

    ``q``, ``qd`` are the rolling state the estimate stands for (``R_c`` and ``psi`` from the no-slip
    condition); ``estimator.x`` is ``(theta, varphi, theta', varphi', theta'')``,
    ``estimator.covariance`` its covariance.
    """

    def __init__(self, params: Params | None = None, plate: Plate | None = None, *,
                 control_period: float = TASK_DEFAULTS["control_period"],
                 camera_latency: float = TASK_DEFAULTS["camera_latency"],
                 camera_noise: float = TASK_DEFAULTS["camera_noise"],
                 encoder_resolution: float = TASK_DEFAULTS["encoder_resolution"],
                 process_noise: tuple[float, float] = PROCESS_NOISE,
                 latency_spread: float | None = None) -> None:
        driven = (params or Params()).replace(frame_drive="velocity")
        self.sim = Simulator(driven, plate) if plate is not None else Simulator(driven)
        self.control_period = checks.real("control_period", control_period, 0.0, 1.0, low_open=True, unit="s")
        self.camera_latency = checks.real("camera_latency", camera_latency, 0.0, 1.0, unit="s")
        self.camera_noise = checks.real("camera_noise", camera_noise, 0.0, 1.0, unit="m")
        self.encoder_resolution = checks.real("encoder_resolution", encoder_resolution, 0.0, 1.0, unit="rad")
        noise = np.array(checks.reals("process_noise", process_noise, 2))
        if (noise <= 0).any():
            raise ValueError(f"process_noise = {process_noise!r} is invalid: must be the frame's jerk [rad/s^3] and the "
                             "ball's acceleration [rad/s^2], both > 0")
        self.process_noise = noise
        self.latency_spread = None if latency_spread is None else checks.real(
            "latency_spread", latency_spread, 0.0, 1.0, low_open=True, unit="s")
        self._latency_prior = self.camera_latency
        self._restart_latency()
        self._records: list[_Record] = []
        self._age = 0.0

    @classmethod
    def for_robot(cls, robot: Robot | str, **settings: Any) -> RollingEstimator:
        """The estimator of a robot (a :class:`butterfly_gym.robot.Robot`, a preset's name or a
        robot file), with its camera's settings where it knows them."""
        robot = as_robot(robot)
        return cls(robot.params, robot.plate(), **{**robot.camera.sensors(), **settings})

    @classmethod
    def for_env(cls, env: Any, *, episode: bool = False, **settings: Any) -> RollingEstimator:
        """The estimator of an env's nominal robot and settings (an env, wrapped or not, or its
        ``RollConfig``). With ``episode``, the robot of the env's current episode (an env after
        ``reset``): a distribution's draw, its parameters and outline known as a lab knows the
        robot it has identified."""
        unwrapped = getattr(env, "unwrapped", env)
        config = getattr(unwrapped, "config", env)
        if getattr(config, "observation_mode", None) != "sensors":
            raise ValueError("the estimator reads the sensor observation: make the env with observation_mode='sensors'")
        names = ("control_period", "camera_latency", "camera_noise", "encoder_resolution")
        if episode:
            if not hasattr(unwrapped, "simulator"):
                raise TypeError("episode=True needs an env after reset, not its RollConfig: the episode's robot is the env's draw")
            sim = unwrapped.simulator()
            params, plate = sim.params, sim.plate
        else:
            params, plate = config.params, config.plate
        return cls(params, plate, **{**{n: getattr(config, n) for n in names}, **settings})

    @property
    def x(self) -> np.ndarray:
        """The estimate ``(theta [rad], varphi [rad], theta' [rad/s], varphi' [rad/s], theta''
        [rad/s^2])`` now."""
        return self._records[-1].x.copy()

    @property
    def covariance(self) -> np.ndarray:
        """The estimate's covariance (5 x 5, units of ``x`` squared)."""
        return self._records[-1].p.copy()

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """The rolling state ``(q, qd)`` of the estimate."""
        theta, varphi, dtheta, dvarphi, _ = self._records[-1].x
        return self.sim.rolling_state(varphi, theta, dvarphi, dtheta)

    def _check(self, obs: Any) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float64)
        dim = len(SENSORS_LIMITS)
        if obs.shape != (dim,) or not np.isfinite(obs).all():
            raise ValueError(f"obs must be one finite sensor observation of shape ({dim},) (observation_mode='sensors'), "
                             f"got shape {obs.shape}")
        return obs

    def reset(self, obs: Any) -> tuple[np.ndarray, np.ndarray]:
        """Starts from the first observation of an episode (the ball taken near rest)."""
        obs = self._check(obs)
        theta = float(np.arctan2(obs[0], obs[1]))
        inertial = float(np.arctan2(obs[2], obs[3]))
        rc = float(np.hypot(obs[2], obs[3])) * CAMERA_SCALE
        angle_sd = max(self.camera_noise / max(rc, 1e-3), 1e-4)
        p = np.diag([self.encoder_resolution**2 / 12 + 1e-8, angle_sd**2 + 1e-6, 0.1**2, 0.1**2, 10.0**2])
        self._age = obs[4] * AGE_SCALE
        self._restart_latency()
        self._records = [_Record(0.0, np.array([theta, inertial + theta, 0.0, 0.0, 0.0]), p)]
        return self.state()

    def update(self, obs: Any) -> tuple[np.ndarray, np.ndarray]:
        """Takes the observation after a control step; returns the rolling state ``(q, qd)``."""
        if not self._records:
            raise RuntimeError("update() needs reset() first")
        obs = self._check(obs)
        dt = self.control_period
        last = self._records[-1]
        now = last.time + dt
        predicted = last.x[0] + dt * last.x[2] + 0.5 * dt * dt * last.x[4]
        last.encoder = predicted + _wrap(float(np.arctan2(obs[0], obs[1])) - predicted)
        self._records.append(_Record(now, last.x, last.p))
        age = obs[4] * AGE_SCALE
        start = len(self._records) - 2
        if age < self._age + dt - 1e-6:
            if self.latency_spread is not None:
                self._learn_latency(now - age, obs)
            shown = now - age - self.camera_latency
            start = self._place_frame(shown, obs)
        self._age = age
        self._refilter(start)
        self._forget()
        return self.state()

    def _restart_latency(self) -> None:
        """The latency back at its prior."""
        self.camera_latency = self._latency_prior
        self._latency_variance = 0.0 if self.latency_spread is None else self.latency_spread**2

    @property
    def latency_sd(self) -> float:
        """[s] The standard deviation of the latency's estimate (0 when it is not estimated)."""
        return float(np.sqrt(self._latency_variance))

    def _frame_angle(self, time: float) -> tuple[float, float]:
        """The frame's angle [rad] and rate [rad/s] at ``time`` [s], from the step holding it."""
        record = max((r for r in self._records if r.time <= time), key=lambda r: r.time, default=self._records[0])
        t = time - record.time
        theta, _, dtheta, _, accel = record.x
        return theta + t * (dtheta + 0.5 * t * accel), dtheta + t * accel

    def _learn_latency(self, arrived: float, obs: np.ndarray) -> None:
        """One frame, arrived at ``arrived`` [s], in the latency's scalar Kalman filter."""
        theta, dtheta = self._frame_angle(arrived - self.camera_latency)
        varphi = float(np.arctan2(obs[2], obs[3])) + theta
        h = 1e-5
        radius = [self.sim.rolling_state(varphi + d, 0.0, 0.0, 0.0)[0][1] for d in (-h, 0.0, h)]
        # the time shown moves back by the latency: the frame angle there by -theta' per second
        slope = -(radius[2] - radius[0]) / (2.0 * h) * dtheta
        innovation = float(np.hypot(obs[2], obs[3])) * CAMERA_SCALE - radius[1]
        spread = slope**2 * self._latency_variance + self.camera_noise**2 + OUTLINE_ERROR**2
        if abs(innovation) > LATENCY_GATE * np.sqrt(spread):
            return
        gain = self._latency_variance * slope / spread
        self.camera_latency = min(max(self.camera_latency + gain * innovation, 0.0), 1.0)
        self._latency_variance *= 1.0 - gain * slope

    def _place_frame(self, shown: float, obs: np.ndarray) -> int:
        """Files a new frame in the step holding the time it shows; returns that step's index."""
        index = max((i for i, r in enumerate(self._records[:-1]) if r.time <= shown), default=0)
        record = self._records[index]
        offset = min(max(shown - record.time, 0.0), self.control_period)
        rc = max(float(np.hypot(obs[2], obs[3])) * CAMERA_SCALE, 1e-3)
        # the time a frame shows is as uncertain as the latency: so is the angle, by the ball's rate
        inertial_rate = record.x[3] - record.x[2]
        variance = (self.camera_noise / rc) ** 2 + self._latency_variance * inertial_rate**2 + 1e-10
        record.frames.append((offset, float(np.arctan2(obs[2], obs[3])), variance))
        return index

    def _refilter(self, start: int) -> None:
        """Runs the filter again from the posterior at step ``start`` to now."""
        for i in range(start, len(self._records) - 1):
            record = self._records[i]
            if record.jacobian is None:
                record.jacobian = self._jacobian(record.x)
            x, p, done = record.x, record.p, 0.0
            for offset, angle, variance in sorted(record.frames):
                x, p = self._predict(x, p, record, offset - done)
                x, p = self._update(x, p, angle, variance, inertial=True)
                done = offset
            x, p = self._predict(x, p, record, self.control_period - done)
            variance = self.encoder_resolution**2 / 12 + 1e-12
            x, p = self._update(x, p, record.encoder, variance, inertial=False)
            nxt = self._records[i + 1]
            nxt.x, nxt.p = x, p

    def _forget(self) -> None:
        """Keeps the steps a late frame can still fall into."""
        horizon = self.camera_latency + 2.0 * self.control_period + 0.05
        while len(self._records) > 2 and self._records[1].time < self._records[-1].time - horizon:
            self._records.pop(0)

    def _flow(self, x: np.ndarray, duration: float) -> np.ndarray:
        """The state after ``duration`` [s] from ``x``: the frame at constant acceleration, the
        ball rolling on it by the simulator."""
        theta, varphi, dtheta, dvarphi, accel = x
        end_rate = dtheta + accel * duration
        frame = [theta + duration * (dtheta + 0.5 * duration * accel), end_rate]
        try:
            self.sim.set_state(*self.sim.rolling_state(varphi, theta, dvarphi, dtheta))
            self.sim.step(end_rate, duration)
        except (SimulationError, ValueError):
            return np.array([frame[0], varphi + duration * dvarphi, frame[1], dvarphi, accel])
        q, qd = self.sim.state()
        return np.array([frame[0], q[2], frame[1], qd[2], accel])

    def _jacobian(self, x: np.ndarray) -> np.ndarray:
        """The Jacobian of one control step's flow at ``x`` (forward differences)."""
        mean = self._flow(x, self.control_period)
        jacobian = np.empty((_DIM, _DIM))
        for j, h in enumerate(_STEPS):
            shifted = x.copy()
            shifted[j] += h
            jacobian[:, j] = (self._flow(shifted, self.control_period) - mean) / h
        return jacobian

    def _predict(self, x: np.ndarray, p: np.ndarray, record: _Record, duration: float) -> tuple[np.ndarray, np.ndarray]:
        """The mean by the flow over ``duration`` [s] of ``record``'s step; the covariance by
        that step's Jacobian, taken in proportion to the duration."""
        if duration <= 1e-12:
            return x, p
        mean = self._flow(x, duration)
        eye = np.eye(_DIM)
        jacobian = eye + (record.jacobian - eye) * (duration / self.control_period)
        t, (jerk, ball) = duration, self.process_noise
        q = np.zeros((_DIM, _DIM))
        frame = jerk**2 * np.array([[t**5 / 20, t**4 / 8, t**3 / 6], [t**4 / 8, t**3 / 3, t**2 / 2], [t**3 / 6, t**2 / 2, t]])
        q[np.ix_([0, 2, 4], [0, 2, 4])] = frame
        q[np.ix_([1, 3], [1, 3])] = ball**2 * np.array([[t**3 / 3, t**2 / 2], [t**2 / 2, t]])
        return mean, jacobian @ p @ jacobian.T + q

    @staticmethod
    def _update(x: np.ndarray, p: np.ndarray, z: float, variance: float, inertial: bool) -> tuple[np.ndarray, np.ndarray]:
        h = np.array([-1.0, 1.0, 0.0, 0.0, 0.0]) if inertial else np.array([1.0, 0.0, 0.0, 0.0, 0.0])
        innovation = _wrap(z - float(h @ x)) if inertial else z - float(h @ x)
        ph = p @ h
        gain = ph / (float(h @ ph) + variance)
        x = x + gain * innovation
        identity_less = np.eye(_DIM) - np.outer(gain, h)
        # Joseph form: stays symmetric and positive
        p = identity_less @ p @ identity_less.T + variance * np.outer(gain, gain)
        return x, p
