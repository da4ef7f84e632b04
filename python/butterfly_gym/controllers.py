"""Controllers for ``ButterflyRoll-v0``.

Each is a callable ``controller(q, qd) -> action`` (normalized torque in [-1, 1]) on a state
``(q, qd)`` with a ``reset()`` for the start of an episode; ``max_torque`` [N m] converts torques
to actions. :class:`OnObservation` makes one act on what the env observes instead: the encoded or
raw observation (with its noise and delay) or the sensors through a
:class:`butterfly_gym.estimation.RollingEstimator`::

    controller = OnObservation.for_env(env, TransverseLQR())
    obs, _ = env.reset(seed=0)
    controller.reset(obs)
    obs, *_ = env.step([controller(obs)])
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from butterfly_gym import checks
from butterfly_gym._native import ENCODED_RATES, ENCODED_RC, MAX_TORQUE, OBSERVATION_MODES, TASK_DEFAULTS, Params, Plate

#: Largest magnitude of a controller's gains and settings (in their own units): far beyond any
#: that rolls, and small enough that torques stay finite.
GAIN_LIMIT = 1e6


def direction_of(value: Any) -> float:
    """A rolling direction: +1 (forward, varphi increasing) or -1 (backward)."""
    if not checks.is_real(value) or value not in (1, -1):
        raise ValueError(f"direction = {value!r} is invalid: must be +1 (forward) or -1 (backward)")
    return float(value)


@dataclass
class ZeroTorque:
    """No torque at all."""

    def reset(self, seed: int | None = None) -> None:
        """Nothing to reset."""

    def __call__(self, q: np.ndarray, qd: np.ndarray) -> float:
        return 0.0


@dataclass
class RandomTorque:
    """Uniform random actions in [-1, 1], seeded at reset."""

    rng: np.random.Generator = field(default_factory=np.random.default_rng)

    def reset(self, seed: int | None = None) -> None:
        """Reseeds the generator."""
        self.rng = np.random.default_rng(seed)

    def __call__(self, q: np.ndarray, qd: np.ndarray) -> float:
        return float(self.rng.uniform(-1.0, 1.0))


@dataclass
class VirtualConstraint:
    """Rolling by a virtual holonomic constraint, as the robot's builders did.

    The frame angle is made a function of the ball angle, ``theta = Theta(varphi) = varphi -
    shape * sin(2 varphi)`` (docs/physics.md section 9; the builders used 0.49 with their conventions,
    0.3 makes a stable gait in this model), tracked by PD on the frame:
    ``u = kp (Theta - theta) + kd (Theta' - theta')`` with ``Theta' = dTheta/dvarphi varphi'``.
    The gait keeps rolling in whichever direction it starts, so an episode starts with a
    launch: ``u = launch_gain (launch_speed - d varphi')`` (d = +1 forward) until the ball's
    speed along the task's direction exceeds ``launch_speed``; then the constraint takes over.
    Defaults found by a small grid search on the default env; fading the hand-over in instead
    of switching was tried and did worse over 100 episodes (46% against 51% success).
    """

    shape: float = 0.3  #: [-] amplitude of the sin(2 varphi) term
    kp: float = 0.2  #: [N m/rad] frame angle gain
    kd: float = 0.06  #: [N m s/rad] frame rate gain
    launch_gain: float = -0.02  #: [N m s/rad]
    launch_speed: float = 0.5  #: [rad/s]
    direction: float = 1.0  #: +1 forward (varphi increasing), -1 backward
    max_torque: float = 0.1  #: [N m] torque of action 1
    launched: bool = False

    def __post_init__(self) -> None:
        for name in ("shape", "kp", "kd", "launch_gain", "launch_speed"):
            setattr(self, name, checks.real(name, getattr(self, name), -GAIN_LIMIT, GAIN_LIMIT))
        self.direction = direction_of(self.direction)
        self.max_torque = checks.real("max_torque", self.max_torque, 0.0, MAX_TORQUE, low_open=True, unit="N m")
        self.launched = checks.flag("launched", self.launched)

    def reset(self, seed: int | None = None) -> None:
        """Starts the launch phase again."""
        self.launched = False

    def torque(self, q: np.ndarray, qd: np.ndarray) -> float:
        """Motor torque [N m] at state ``(q, qd)``."""
        theta, _, varphi, _ = q
        dtheta, _, dvarphi, _ = qd
        speed = self.direction * dvarphi
        self.launched = self.launched or speed > self.launch_speed
        if not self.launched:
            return self.direction * self.launch_gain * (self.launch_speed - speed)
        target = varphi - self.shape * np.sin(2.0 * varphi)
        rate = (1.0 - 2.0 * self.shape * np.cos(2.0 * varphi)) * dvarphi
        return self.kp * (target - theta) + self.kd * (rate - dtheta)

    def __call__(self, q: np.ndarray, qd: np.ndarray) -> float:
        return float(np.clip(self.torque(q, qd) / self.max_torque, -1.0, 1.0))


#: Transverse designs kept (the most recently used): enough for an evaluation's robots and
#: directions, bounded so that a program trying many half-lap times does not keep them all.
DESIGN_CACHE_SIZE = 16
_DESIGNS: OrderedDict[tuple[float, float, str, str], Any] = OrderedDict()


def transverse_design(half_lap: float = 1.75, direction: float = 1.0, params: Params | None = None,
                      plate: Plate | None = None):
    """The :class:`butterfly_gym.vhc.TransverseDesign` of a robot (default: the default robot;
    the last :data:`DESIGN_CACHE_SIZE` cached by value: a design takes a few seconds)."""
    from butterfly_gym.vhc import RollingModel, TransverseDesign, UprightConstraint

    key = (float(half_lap), float(direction), repr(params.to_dict()) if params else "", repr(plate) if plate else "")
    if key not in _DESIGNS:
        model = RollingModel(params, plate)
        _DESIGNS[key] = TransverseDesign(model, UprightConstraint(plate, model.params), half_lap=half_lap, direction=direction)
        while len(_DESIGNS) > DESIGN_CACHE_SIZE:
            _DESIGNS.popitem(last=False)
    _DESIGNS.move_to_end(key)
    return _DESIGNS[key]


@dataclass
class TransverseLQR:
    """Orbital stabilization of rolling on a virtual constraint, as the robot's builders did:
    partial feedback linearization of the frame and a periodic LQR on the transverse
    coordinates ``(I, y, y')`` (:mod:`butterfly_gym.vhc`), at a commanded half-lap time, in
    the commanded direction. The model is the default robot unless a ``design`` is given.

    An episode starts with a launch from rest: the frame is tilted off the constraint by
    ``launch_tilt`` times ``1 - s`` (``s``: the ball's speed in the commanded direction over the
    orbit's speed there; ``y`` tracked with ``y'' = -launch_kp (y - y_launch) - launch_kd y'``,
    with the sign that rolls the ball in the commanded direction) until ``s`` reaches
    ``launch_fraction``; then the transverse controller takes over, until ``s`` has stayed
    below ``relaunch_fraction`` for ``relaunch_after`` (the ball stopped, as the frame's bearing
    friction can hold it where the feedback's torque is smaller; the time counted in holds,
    so never with ``hold = 0``): then the launch starts again.

    The torque is held for ``hold`` (the control period of a zero-order hold): it is the torque
    of the state predicted half a hold ahead, the middle of the interval it acts over, by the
    design's rolling model under the torque the controller gave last. Evaluated at the
    sampled state instead (``hold = 0``), the feedback comes half a step late: on the calibrated
    robot at 100 Hz that drops every ball (docs/control.md).
    """

    half_lap: float = 1.75  #: [s] commanded time of half a lap
    direction: float = 1.0  #: +1 forward (varphi increasing), -1 backward
    launch_tilt: float = 0.15  #: [rad]
    launch_kp: float = 100.0  #: [1/s^2]
    launch_kd: float = 20.0  #: [1/s]
    launch_fraction: float = 0.9  #: [-]
    relaunch_fraction: float = 0.2  #: [-]
    relaunch_after: float = 0.5  #: [s]
    max_torque: float = 0.1  #: [N m] torque of action 1
    hold: float = TASK_DEFAULTS["control_period"]  #: [s] how long each torque is held (0: no prediction)
    design: object = None  #: a TransverseDesign (default: the default robot's)
    launched: bool = False
    last_torque: float = 0.0  #: [N m] the torque given last (after the clip)
    stopped_for: float = 0.0  #: [s] how long the launched ball has been below relaunch_fraction

    def __post_init__(self) -> None:
        self.half_lap = checks.real("half_lap", self.half_lap, 0.0, 100.0, low_open=True, unit="s")
        self.direction = direction_of(self.direction)
        self.launch_tilt = checks.real("launch_tilt", self.launch_tilt, -1.5, 1.5, unit="rad")
        self.launch_kp = checks.real("launch_kp", self.launch_kp, 0.0, GAIN_LIMIT, unit="1/s^2")
        self.launch_kd = checks.real("launch_kd", self.launch_kd, 0.0, GAIN_LIMIT, unit="1/s")
        self.launch_fraction = checks.real("launch_fraction", self.launch_fraction, 0.0, 1.0, low_open=True)
        self.relaunch_fraction = checks.real("relaunch_fraction", self.relaunch_fraction, 0.0, self.launch_fraction)
        self.relaunch_after = checks.real("relaunch_after", self.relaunch_after, 0.0, 100.0, low_open=True, unit="s")
        self.stopped_for = checks.real("stopped_for", self.stopped_for, 0.0, 100.0, unit="s")
        self.max_torque = checks.real("max_torque", self.max_torque, 0.0, MAX_TORQUE, low_open=True, unit="N m")
        self.hold = checks.real("hold", self.hold, 0.0, 1.0, unit="s")
        self.launched = checks.flag("launched", self.launched)
        self.last_torque = checks.real("last_torque", self.last_torque, -MAX_TORQUE, MAX_TORQUE, unit="N m")
        if self.design is None:
            self.design = transverse_design(float(self.half_lap), float(self.direction))

    def reset(self, seed: int | None = None) -> None:
        """Starts the launch phase again."""
        self.launched = False
        self.last_torque = 0.0
        self.stopped_for = 0.0

    def ahead(self, q: np.ndarray, qd: np.ndarray) -> tuple[float, float, float, float]:
        """``(theta, varphi, theta', varphi')`` half a hold after ``(q, qd)``, by the design's
        rolling model under the last torque (constant accelerations over the half hold)."""
        theta, phi, dtheta, dphi = float(q[0]), float(q[2]), float(qd[0]), float(qd[2])
        h = 0.5 * self.hold
        if h == 0.0:
            return theta, phi, dtheta, dphi
        ddtheta, ddphi = self.design.model.accelerations(theta, phi, dtheta, dphi, self.last_torque)
        return (theta + h * (dtheta + 0.5 * h * ddtheta), phi + h * (dphi + 0.5 * h * ddphi),
                dtheta + h * ddtheta, dphi + h * ddphi)

    def torque(self, q: np.ndarray, qd: np.ndarray) -> float:
        """Motor torque [N m] to hold from state ``(q, qd)``."""
        d = self.design
        theta, phi, dtheta, dphi = self.ahead(q, qd)
        progress = self.direction * dphi / abs(float(d.orbit.speed(phi)))
        self.stopped_for = self.stopped_for + self.hold if self.launched and progress < self.relaunch_fraction else 0.0
        if self.stopped_for >= self.relaunch_after:
            self.launched, self.stopped_for = False, 0.0
        self.launched = self.launched or progress >= self.launch_fraction
        if self.launched:
            return d.torque(theta, phi, dtheta, dphi)
        _, y, dy = d.transverse(theta, phi, dtheta, dphi)
        # the tilt fades as the ball approaches the orbit's speed, so the hand-over is smooth
        target = self.launch_tilt * d.launch_tilt(phi) * min(1.0, max(0.0, 1.0 - progress))
        return d.torque(theta, phi, dtheta, dphi, v=-self.launch_kp * (y - target) - self.launch_kd * dy)

    def __call__(self, q: np.ndarray, qd: np.ndarray) -> float:
        action = float(np.clip(self.torque(q, qd) / self.max_torque, -1.0, 1.0))
        self.last_torque = action * self.max_torque
        return action


def decode(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The state ``(q, qd)`` an encoded observation shows (angles wrapped; ``varphi`` taken as
    ``theta`` plus the wrapped difference, so that ``varphi - theta`` is right)."""
    o = np.asarray(obs, dtype=np.float64)
    theta = np.arctan2(o[0], o[1])
    varphi = theta + np.arctan2(o[4], o[5])
    q = np.array([theta, ENCODED_RC[0] + ENCODED_RC[1] * o[6], varphi, np.arctan2(o[7], o[8])])
    return q, np.array(ENCODED_RATES) * o[9:13]


@dataclass
class OnObservation:
    """A state controller acting on an env's observation: ``"raw"`` read as ``(q, qd)``,
    ``"encoded"`` decoded (:func:`decode`), ``"sensors"`` through ``estimator`` (a
    :class:`butterfly_gym.estimation.RollingEstimator`). Never the true state."""

    controller: Any
    observation_mode: str = "encoded"
    estimator: Any = None
    _fresh: bool = True

    def __post_init__(self) -> None:
        if self.observation_mode not in OBSERVATION_MODES:
            raise ValueError(f"observation_mode = {self.observation_mode!r} is invalid: must be one of {list(OBSERVATION_MODES)}")
        if self.observation_mode == "sensors" and self.estimator is None:
            raise ValueError("the sensor observation needs an estimator (butterfly_gym.estimation.RollingEstimator)")

    @classmethod
    def for_env(cls, env: Any, controller: Any, **estimator_settings: Any) -> OnObservation:
        """``controller`` on the observation of ``env`` (an env, wrapped or not, or its
        ``RollConfig``), with an estimator of its nominal robot for the sensor observation
        (``RollingEstimator.for_env``'s settings: ``episode=True`` the episode's robot)."""
        from butterfly_gym.estimation import RollingEstimator

        config = getattr(getattr(env, "unwrapped", env), "config", env)
        mode = config.observation_mode
        estimator = RollingEstimator.for_env(env, **estimator_settings) if mode == "sensors" else None
        return cls(controller, mode, estimator)

    def reset(self, obs: Any, seed: int | None = None) -> None:
        """Starts an episode at its first observation."""
        self.controller.reset(seed)
        if self.estimator is not None:
            self.estimator.reset(obs)
        self._fresh = True

    def state(self, obs: Any) -> tuple[np.ndarray, np.ndarray]:
        """The state the controller acts on at observation ``obs``."""
        if self.observation_mode == "raw":
            o = np.asarray(obs, dtype=np.float64)
            return o[:4], o[4:]
        if self.observation_mode == "encoded":
            return decode(obs)
        fresh, self._fresh = self._fresh, False
        return self.estimator.state() if fresh else self.estimator.update(obs)

    def __call__(self, obs: Any) -> float:
        return float(self.controller(*self.state(obs)))
