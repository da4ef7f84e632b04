"""The Butterfly robot built in MuJoCo, for side-by-side physics checks.

The plate is a chain of capsules along the outline (their surface on the outline: the centre
line offset inward by the capsule radius) on a body that is either fixed to the world (the frame
held still) or turns on a hinge with the frame's inertia, bearing friction and a torque motor
(the frame free). The ball is planar (slide x, slide z, hinge about the axis) with the robot's
mass and inertia and the effective rolling radius ``R = sqrt(R_b^2 - (d/2)^2)`` as its sphere
radius, so both simulators solve the same planar problem. How the model is built and stepped is
a :class:`Build`: MuJoCo's defaults at 1 ms and at its default 2 ms, and a build tuned for this
problem (:data:`TUNED`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from butterfly_gym._native import Params, Plate

#: Capsule radius [m].
CAPSULE_RADIUS = 2e-3


@dataclass(frozen=True)
class Build:
    """How the MuJoCo model is built and stepped (MuJoCo's defaults unless said)."""

    #: Column label in the benchmark tables.
    label: str
    #: Time step [s] (MuJoCo's default 2 ms).
    timestep: float = 2e-3
    #: Capsules along the outline (256: chords of about 3 mm, 15 um from the true curve).
    segments: int = 256
    #: Friction cone, ``pyramidal`` (default) or ``elliptic``.
    cone: str = "pyramidal"
    #: ``Euler`` (default), ``implicitfast``, ``implicit`` or ``RK4``.
    integrator: str = "Euler"
    #: Contact softness: time constant [s] and damping ratio (default 0.02 s, 1).
    solref: tuple[float, float] = (0.02, 1.0)
    #: Ratio of frictional to normal constraint impedance (default 1; larger: harder friction).
    impratio: float = 1.0
    #: Iterations of the post-solve that removes slip from the soft friction (default 0).
    noslip_iterations: int = 0


#: MuJoCo's defaults at a 1 ms step.
DEFAULTS_1MS = Build("MuJoCo 1 ms", timestep=1e-3)
#: MuJoCo's defaults, its default 2 ms step included.
DEFAULTS_2MS = Build("MuJoCo 2 ms")
#: Tuned as an expert would for a hard rigid contact: elliptic cone with hard friction
#: (impratio 10) and a no-slip post-solve, implicitfast, and the stiffest contact the 1 ms step
#: allows (MuJoCo clamps the time constant to two steps). Fewer, longer capsules are cheaper but
#: drop the ball under the policy's torques (:data:`VARIANTS`, ``python -m
#: bench.physics``); a mesh is no option, MuJoCo collides with a mesh's convex hull
#: and the figure-eight is not convex.
TUNED = Build("MuJoCo tuned", timestep=1e-3, cone="elliptic", integrator="implicitfast", solref=(0.002, 1.0), impratio=10.0,
              noslip_iterations=10)
#: Every build the benchmark compares.
BUILDS = (DEFAULTS_1MS, DEFAULTS_2MS, TUNED)
#: What each setting of the tuned build is worth: the tuned build with one thing changed.
VARIANTS = (
    TUNED,
    replace(TUNED, label="128 capsules", segments=128),
    replace(TUNED, label="64 capsules", segments=64),
    replace(TUNED, label="Euler", integrator="Euler"),
    replace(TUNED, label="impratio 1", impratio=1.0),
    replace(TUNED, label="no noslip", noslip_iterations=0),
    replace(TUNED, label="0.5 ms, solref 1 ms", timestep=5e-4, solref=(1e-3, 1.0)),
)


def outline_points(plate: Plate, count: int, inset: float) -> np.ndarray:
    """``count`` points equally spaced in arc length along the outline, moved ``inset`` [m]
    inward along the normal; shape (count, 2) as (x, z) with z up at theta = 0."""
    phi = np.linspace(-np.pi, np.pi, 20 * count + 1)
    points = np.array([plate.point(a) for a in phi])
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    chosen = np.interp(np.linspace(0.0, arc[-1], count, endpoint=False), arc, phi)
    return np.array([np.subtract(plate.point(a), np.multiply(inset, plate.normal(a))) for a in chosen])


def model_xml(params: Params, plate: Plate, friction: float, build: Build = DEFAULTS_1MS, free_frame: bool = False,
              rolling: float = 0.0) -> str:
    """MJCF of the plate (held still, or free on its bearing under a torque motor) and the
    planar ball, with friction coefficient ``friction`` and MuJoCo's rolling friction ``rolling``
    [m] (a couple of ``rolling`` times the normal force; 0: none). Angles about the axis are
    taken about -y, so that the frame angle and the ball's spin have our signs (counter-clockwise
    seen with x to the right and z up)."""
    points = outline_points(plate, build.segments, CAPSULE_RADIUS)
    capsules = "\n".join(
        f'      <geom type="capsule" size="{CAPSULE_RADIUS}" fromto="{a[0]} 0 {a[1]} {b[0]} 0 {b[1]}"/>'
        for a, b in zip(points, np.roll(points, -1, axis=0))
    )
    frame = ""
    motor = ""
    if free_frame:
        frame = (f'      <joint name="frame" type="hinge" axis="0 -1 0" damping="{params.frame_viscous}" '
                 f'frictionloss="{params.frame_coulomb}"/>\n'
                 f'      <inertial pos="0 0 0" mass="1" diaginertia="{params.frame_inertia} {params.frame_inertia} '
                 f'{params.frame_inertia}"/>\n')
        motor = '  <actuator><motor name="motor" joint="frame" gear="1"/></actuator>\n'
    j = params.ball_inertia
    timeconst, damping = build.solref
    return f"""<mujoco model="butterfly">
  <option timestep="{build.timestep}" gravity="0 0 {-params.gravity}" cone="{build.cone}" integrator="{build.integrator}"
          impratio="{build.impratio}" noslip_iterations="{build.noslip_iterations}">
    <flag energy="enable"/>
  </option>
  <default><geom friction="{friction} 0 {rolling}" condim="{6 if rolling else 3}" solref="{timeconst} {damping}"/></default>
  <worldbody>
    <body name="plate">
{frame}{capsules}
    </body>
    <body name="ball">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <joint name="spin" type="hinge" axis="0 -1 0"/>
      <inertial pos="0 0 0" mass="{params.ball_mass}" diaginertia="{j} {j} {j}"/>
      <geom name="ball" type="sphere" size="{params.effective_radius}"/>
    </body>
  </worldbody>
{motor}</mujoco>"""


class MujocoBall:
    """The MuJoCo model, its state set from ours: ``q = (theta, R_c, varphi, psi)`` and ``qd``."""

    def __init__(self, params: Params, plate: Plate, friction: float, build: Build = DEFAULTS_1MS, free_frame: bool = False,
                 rolling: float = 0.0) -> None:
        import mujoco

        self.mujoco = mujoco
        self.build = build
        self.free_frame = free_frame
        self.model = mujoco.MjModel.from_xml_string(model_xml(params, plate, friction, build, free_frame, rolling))
        self.data = mujoco.MjData(self.model)
        self._ball = 1 if free_frame else 0

    def set_state(self, q, qd) -> None:
        """Our state, mapped to MuJoCo's: the ball centre's world position and velocity, its
        absolute spin ``theta + psi``, and the frame angle when the frame is free."""
        self.mujoco.mj_resetData(self.model, self.data)
        theta, rc, varphi, psi = q
        dtheta, drc, dvarphi, dpsi = qd
        angle, rate = varphi - theta, dvarphi - dtheta
        s, c = np.sin(angle), np.cos(angle)
        b = self._ball
        self.data.qpos[b:b + 3] = rc * s, rc * c, theta + psi
        self.data.qvel[b:b + 3] = drc * s + rc * rate * c, drc * c - rc * rate * s, dtheta + dpsi
        if self.free_frame:
            self.data.qpos[0], self.data.qvel[0] = theta, dtheta
        self.mujoco.mj_forward(self.model, self.data)

    def place(self, rc: float, varphi: float) -> None:
        """Ball at rest with its centre at ``R_c (sin varphi, cos varphi)``, frame at rest at 0."""
        self.set_state((0.0, rc, varphi, 0.0), (0.0, 0.0, 0.0, 0.0))

    def steps_per(self, period: float) -> int:
        """MuJoCo steps in ``period`` [s]."""
        return round(period / self.model.opt.timestep)

    def step(self, steps: int = 1, torque: float = 0.0) -> None:
        """``steps`` steps with motor torque ``torque`` [N m] (free frame only)."""
        if self.free_frame:
            self.data.ctrl[0] = torque
        self.mujoco.mj_step(self.model, self.data, nstep=steps)

    @property
    def centre(self) -> np.ndarray:
        """Ball centre (x, z) in the world [m]."""
        return self.data.qpos[self._ball:self._ball + 2].copy()

    @property
    def frame_angle(self) -> float:
        """Frame angle [rad] (0 for a held frame)."""
        return float(self.data.qpos[0]) if self.free_frame else 0.0

    @property
    def energy(self) -> float:
        """Kinetic plus gravitational energy [J] (potential zero at the axis height)."""
        return float(self.data.energy[0] + self.data.energy[1])

    @property
    def penetration(self) -> float:
        """Deepest penetration of the ball into the plate now [m] (0 without contact)."""
        depths = [-self.data.contact[i].dist for i in range(self.data.ncon)]
        return max([0.0, *depths])

    @property
    def touching(self) -> bool:
        return self.data.ncon > 0


class MujocoRobot:
    """A robot (:class:`butterfly_gym.robot.Robot`) in MuJoCo, stepped as :class:`butterfly_gym.Simulator`
    is (``set_state``, ``step(torque, duration)``, ``state``, ``rolling_state``), so that
    :mod:`butterfly_gym.validate` judges it by the same replays of a robot's logs. The frame is
    free on its bearing (inertia, viscous and Coulomb friction; the torque bias added to the
    motor's), friction is the static coefficient times the groove factor, and the Coulomb
    rolling resistance is MuJoCo's rolling friction (the lever arm times the groove factor; the
    viscous part has no counterpart and is left out). Each step of ``duration`` is taken in
    equal MuJoCo steps no longer than the build's time step."""

    def __init__(self, params: Params, plate: Plate, build: Build = TUNED) -> None:
        from butterfly_gym._native import Simulator

        groove = params.groove_factor
        self.ball = MujocoBall(params, plate, params.friction_static * groove, build, free_frame=True,
                               rolling=params.rolling_resistance * groove)
        self.geometry = Simulator(params, plate)
        self.bias = params.frame_torque_bias
        self.timestep = build.timestep
        self._varphi = 0.0

    def rolling_state(self, varphi: float, theta: float, varphi_rate: float, theta_rate: float):
        """A rolling state on the robot's offset curve (from :meth:`butterfly_gym.Simulator.rolling_state`)."""
        return self.geometry.rolling_state(varphi, theta, varphi_rate, theta_rate)

    def rest_state(self, varphi: float, theta: float):
        """The ball at rest on the robot's offset curve (from :meth:`butterfly_gym.Simulator.rest_state`)."""
        return self.geometry.rest_state(varphi, theta)

    def set_state(self, q, qd) -> None:
        self.ball.set_state(q, qd)
        self._varphi = float(q[2])

    def step(self, torque: float, duration: float) -> None:
        steps = max(1, int(np.ceil(duration / self.timestep - 1e-9)))
        self.ball.model.opt.timestep = duration / steps
        self.ball.step(steps, torque + self.bias)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Our ``(q, qd)`` of MuJoCo's state (``varphi`` continued from the last one, unwrapped)."""
        theta, x, z, spin = self.ball.data.qpos[:4]
        dtheta, dx, dz, dspin = self.ball.data.qvel[:4]
        rc2 = x * x + z * z
        angle = np.arctan2(x, z)
        varphi = angle + theta
        varphi = self._varphi + (varphi - self._varphi + np.pi) % (2.0 * np.pi) - np.pi
        self._varphi = float(varphi)
        dangle = (z * dx - x * dz) / rc2
        rc = np.sqrt(rc2)
        q = np.array([theta, rc, varphi, spin - theta])
        qd = np.array([dtheta, (x * dx + z * dz) / rc, dangle + dtheta, dspin - dtheta])
        return q, qd
