"""Controllers for ``ButterflyRoll-v0`` that act on the raw state ``(q, qd)``.

Each is a callable ``controller(q, qd) -> action`` (normalized torque in [-1, 1]) with a
``reset()`` for the start of an episode; ``max_torque`` [N m] converts torques to actions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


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
