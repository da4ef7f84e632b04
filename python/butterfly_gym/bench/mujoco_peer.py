"""The Butterfly robot built in MuJoCo the way a user would, for side-by-side physics checks.

The plate is a chain of capsules along the outline (their surface on the outline: the centre
line offset inward by the capsule radius), fixed to the world with the frame held still; the
ball is planar (slide x, slide z, hinge about the axis) with the robot's mass and inertia and
the effective rolling radius ``R = sqrt(R_b^2 - (d/2)^2)`` as its sphere radius, so both
simulators solve the same planar problem. MuJoCo's defaults otherwise (soft contacts with
solref 0.02 s, pyramidal friction cone, semi-implicit Euler) at a 1 ms step.
"""

from __future__ import annotations

import numpy as np

from butterfly_gym._native import Params, Plate

#: Capsules along the outline (default 256: chords of about 3 mm, 15 um from the true curve).
SEGMENTS = 256
#: Capsule radius [m].
CAPSULE_RADIUS = 2e-3
#: MuJoCo time step [s].
TIME_STEP = 1e-3


def outline_points(plate: Plate, count: int, inset: float) -> np.ndarray:
    """``count`` points equally spaced in arc length along the outline, moved ``inset`` [m]
    inward along the normal; shape (count, 2) as (x, z) with z up at theta = 0."""
    phi = np.linspace(-np.pi, np.pi, 20 * count + 1)
    points = np.array([plate.point(a) for a in phi])
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    chosen = np.interp(np.linspace(0.0, arc[-1], count, endpoint=False), arc, phi)
    return np.array([np.subtract(plate.point(a), np.multiply(inset, plate.normal(a))) for a in chosen])


def model_xml(params: Params, plate: Plate, friction: float, segments: int = SEGMENTS) -> str:
    """MJCF of the plate held still and the planar ball (friction coefficient ``friction``)."""
    points = outline_points(plate, segments, CAPSULE_RADIUS)
    capsules = "\n".join(
        f'      <geom type="capsule" size="{CAPSULE_RADIUS}" fromto="{a[0]} 0 {a[1]} {b[0]} 0 {b[1]}"/>'
        for a, b in zip(points, np.roll(points, -1, axis=0))
    )
    j = params.ball_inertia
    return f"""<mujoco model="butterfly">
  <option timestep="{TIME_STEP}" gravity="0 0 {-params.gravity}">
    <flag energy="enable"/>
  </option>
  <default><geom friction="{friction} 0 0" condim="3"/></default>
  <worldbody>
    <body name="plate">
{capsules}
    </body>
    <body name="ball">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <joint name="spin" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="{params.ball_mass}" diaginertia="{j} {j} {j}"/>
      <geom name="ball" type="sphere" size="{params.effective_radius}"/>
    </body>
  </worldbody>
</mujoco>"""


class MujocoBall:
    """The MuJoCo model with the ball centre placed by polar coordinates ``(R_c, varphi)``."""

    def __init__(self, params: Params, plate: Plate, friction: float, segments: int = SEGMENTS) -> None:
        import mujoco

        self.mujoco = mujoco
        self.model = mujoco.MjModel.from_xml_string(model_xml(params, plate, friction, segments))
        self.data = mujoco.MjData(self.model)

    def place(self, rc: float, varphi: float) -> None:
        """Ball at rest with its centre at ``R_c (sin varphi, cos varphi)``."""
        self.mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:2] = rc * np.sin(varphi), rc * np.cos(varphi)
        self.mujoco.mj_forward(self.model, self.data)

    def step(self, steps: int = 1) -> None:
        self.mujoco.mj_step(self.model, self.data, nstep=steps)

    @property
    def centre(self) -> np.ndarray:
        """Ball centre (x, z) [m]."""
        return self.data.qpos[:2].copy()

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
