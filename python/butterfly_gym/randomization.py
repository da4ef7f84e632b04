"""The robot distribution: what is uncertain about a real Butterfly robot, drawn per episode.

Around a calibrated robot (the env given ``robot=``) the distribution is re-centred on it:
:data:`CALIBRATED_SPREAD`.

``gym.make("ButterflyRoll-v0", domain_randomization="robot")`` draws, at every reset and from
the env's seed, each entry of :data:`ROBOT_RANGES` uniformly from its range;
``robot_ranges={...}`` replaces entries. Where the ranges come from:

- ``frame_inertia`` [kg m^2]: the literature's 1.581e-3 and the 8.8e-4 identified on one real
  robot, and around them.
- ``friction_static``, ``friction_kinetic`` [-]: not published; kinetic is drawn no higher than
  static.
- ``restitution`` [-], ``frame_coulomb`` [N m] (about 0.002 seen on a real robot).
- ``ball_mass``, ``max_torque``: factors on the env's values (ball inertia scales with the mass).
- ``plates``: drawn with equal probability, then deviated by a smooth random change of the polar
  radius with a peak drawn up to ``outline_deviation`` [m] (a manufacturing tolerance: harmonics 1
  to 6, kept only where the ball still touches at one point).
- ``observation_noise``: scale of the env's observation noise; ``latency`` [control steps]:
  sensing delay, both ends included (the exact-state observations).
- ``camera_latency``, ``camera_rate``, ``camera_noise``: factors on the sensor observation's
  camera (``observation_mode="sensors"``); the noise's reaches 0.2 mm on the real robot's.
- ``scale`` in [0, 1]: the width of the whole distribution. Every range is pulled towards the
  nominal robot (the env's parameters and plate, no noise, no delay) by this factor, the outline
  deviation scaled, the other plates drawn with this factor times their probability; 0 is the
  nominal robot. A curriculum widens it: ``ButterflyVecEnv.set_robot_scale``.
"""

from __future__ import annotations

from typing import Any

from butterfly_gym._native import ROBOT_RANGES as CORE_ROBOT_RANGES
from butterfly_gym._native import Params, Plate
from butterfly_gym.plates import Butterfly, Measured

__all__ = ["ROBOT_RANGES", "CALIBRATED_SPREAD", "calibrated_ranges", "robot_ranges"]

#: Default ranges of ``domain_randomization="robot"`` (see the module docstring), as the core
#: defines them (``butterfly_core::randomization::RobotRanges``). ``plates``
#: ``None`` means the nominal butterfly and the measured outline when the env's plate is the
#: nominal butterfly, else the env's plate alone.
ROBOT_RANGES: dict[str, Any] = dict(CORE_ROBOT_RANGES)


#: The robot distribution around a calibrated robot (an env given ``robot=``): each entry a factor
#: range on the robot's value, wider than the identification's standard errors (docs/robot.md:
#: 0.3% on the frame's inertia, 1-5% on its friction, 3% on the ball's effective mass, whose fits
#: on different logs and settings span 0.43-0.50 g) to cover
#: what one robot's logs cannot tell, the spread between robots and between sessions (the two ball
#: logs' outlines differ by 0.5 mm, covered by ``outline_deviation``); the friction coefficients
#: and restitution, which the logs do not identify, keep the ranges of :data:`ROBOT_RANGES`, and
#: the latency's range reaches the camera's 27 ms. The torque bias and the rolling resistance
#: stay at the robot's values.
CALIBRATED_SPREAD: dict[str, Any] = {
    "frame_inertia": (0.85, 1.15),
    "frame_coulomb": (0.6, 1.4),
    "ball_mass": (0.7, 1.5),
    "latency": (0, 3),
}


def calibrated_ranges(params: Params, spread: dict[str, Any] | None = None) -> dict[str, Any]:
    """:data:`ROBOT_RANGES` re-centred on a calibrated robot's ``params``: :data:`CALIBRATED_SPREAD`,
    with the entries of ``spread`` (the same keys) replacing its own."""
    spread = {**CALIBRATED_SPREAD, **(spread or {})}
    unknown = set(spread) - set(CALIBRATED_SPREAD)
    if unknown:
        raise ValueError(f"spread: unknown entries {sorted(unknown)}; valid: {sorted(CALIBRATED_SPREAD)}")
    ranges = dict(ROBOT_RANGES)
    for name in ("frame_inertia", "frame_coulomb"):
        lo, hi = spread[name]
        ranges[name] = (lo * getattr(params, name), hi * getattr(params, name))
    ranges["ball_mass"] = tuple(spread["ball_mass"])
    ranges["latency"] = tuple(spread["latency"])
    return ranges


def robot_ranges(plate: Plate, overrides: dict[str, Any] | None = None, centre: Params | None = None) -> dict[str, Any]:
    """The ranges of the robot distribution for an env on ``plate``: :data:`ROBOT_RANGES`, or with
    a calibrated robot's parameters ``centre`` :func:`calibrated_ranges`, with ``overrides``
    (checked by the native batch)."""
    if overrides is not None and not isinstance(overrides, dict):
        raise TypeError(f"robot_ranges must be a dict, got {type(overrides).__name__}")
    base = ROBOT_RANGES if centre is None else calibrated_ranges(centre)
    ranges = {**base, **(overrides or {})}
    if ranges["plates"] is None:
        nominal = repr(plate) == repr(Butterfly()) and centre is None
        ranges["plates"] = [Butterfly(), Measured()] if nominal else [plate]
    return ranges
