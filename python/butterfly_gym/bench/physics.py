"""Physics side by side with MuJoCo: the same planar scenarios in both simulators.

- circle: the ball starts at rest 0.1 rad from the top of a circular plate (radius 0.1 m),
  friction coefficient 1; where it leaves the plate, and how often contact switched off before.
- rolling: the ball rolls in the butterfly's waist from rest at varphi = 0.3 rad for 10 s;
  energy drift (as a fraction of the oscillation's energy), deepest penetration, contact losses.
- rest: the ball lies at rest in the waist for 10 s; creep (largest displacement of its centre
  from the exact rest position) and penetration.

Speed: simulated seconds per wall second over the rolling scenario in 10 ms calls (the env's
control period): ``Simulator.step(0, 0.01)`` against ``mj_step(nstep=10)``. The frame is held
still in every scenario (velocity drive at zero in ours, the plate fixed in MuJoCo's).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from butterfly_gym._native import Params, Plate, Simulator
from butterfly_gym.bench.mujoco_peer import MujocoBall

#: Friction coefficient of the comparisons (MuJoCo's default; ours divided by the groove factor
#: so that both bound friction by 1 times the in-plane normal force).
FRICTION = 1.0
#: Duration of the rolling and rest scenarios [s].
DURATION = 10.0
#: Start of the circle scenario [rad from the top].
CIRCLE_START = 0.1


def _ours(plate: Plate, friction: float = FRICTION) -> Simulator:
    p = Params(frame_drive="velocity")
    mu = friction / p.groove_factor
    return Simulator(p.replace(friction_static=mu, friction_kinetic=mu), plate)


def circle() -> dict[str, Any]:
    """Separation angle [rad] and contact losses before it, ours (friction 1 and rolling without
    slip, whose analytic answer is ``acos(2 cos a0 / (3 + k))``) and MuJoCo's."""
    plate = Plate.circle(0.1)
    results: dict[str, Any] = {}
    for label, friction in (("ours", FRICTION), ("ours, no slip", 1e6)):
        sim = _ours(plate, friction)
        sim.set_state(*sim.rest_state(CIRCLE_START))
        while sim.time < 2.0 and "lift_off" not in [e[1] for e in sim.last_events]:
            sim.step(0.0, 0.01)
        lift = next(e for e in sim.last_events if e[1] == "lift_off")
        results[label] = {"angle": float(lift[2][2]), "contact_losses": sim.event_counts["lift_off"]}
    p = Params()
    results["analytic, no slip"] = float(np.arccos(2.0 * np.cos(CIRCLE_START) / (3.0 + p.inertia_ratio)))
    peer = MujocoBall(p, plate, FRICTION)
    q, _ = _ours(plate).rest_state(CIRCLE_START)
    peer.place(q[1], q[2])
    losses, angle, was = 0, None, peer.touching
    # separated once the ball is 1 mm off the circle; it left at the last loss of contact
    while np.hypot(*peer.centre) - 0.1 - p.effective_radius < 1e-3 and peer.data.time < 2.0:
        peer.step()
        if was and not peer.touching:
            losses, angle = losses + 1, float(np.arctan2(*peer.centre))
        was = peer.touching
    results["mujoco"] = {"angle": angle, "contact_losses": losses}
    return results


def rolling() -> dict[str, Any]:
    """Energy drift, penetration [m] and contact losses over 10 s of rolling in the waist."""
    plate = Plate.butterfly()
    sim = _ours(plate)
    q, qd = sim.rest_state(0.3)
    rest_energy = Params().ball_mass * Params().gravity * sim.rest_state(0.0)[0][1]
    sim.set_state(q, qd)
    e0, drift, gap = sim.energy(), 0.0, 0.0
    while sim.time < DURATION - 1e-9:
        sim.step(0.0, 0.01)
        drift, gap = max(drift, abs(sim.energy() - e0)), max(gap, abs(sim.gap()))
    ours = {
        "energy_drift": drift / (e0 - rest_energy),
        "penetration": gap,
        "contact_losses": sim.event_counts["lift_off"],
        "slip_starts": sim.event_counts["slip_start"],
    }
    peer = MujocoBall(Params(), plate, FRICTION)
    peer.place(q[1], q[2])
    e0, drift, depth, losses, was = peer.energy, 0.0, 0.0, 0, peer.touching
    for _ in range(round(DURATION / peer.model.opt.timestep)):
        peer.step()
        drift, depth = max(drift, abs(peer.energy - e0)), max(depth, peer.penetration)
        losses += was and not peer.touching
        was = peer.touching
    mujoco = {"energy_drift": drift / (e0 - rest_energy), "penetration": depth, "contact_losses": losses}
    return {"ours": ours, "mujoco": mujoco}


def rest() -> dict[str, Any]:
    """Creep [m] and penetration [m] of the ball lying in the waist for 10 s."""
    plate = Plate.butterfly()
    sim = _ours(plate)
    q, qd = sim.rest_state(0.0)
    sim.set_state(q, qd)
    centre = q[1] * np.array([np.sin(q[2]), np.cos(q[2])])
    creep = 0.0
    while sim.time < DURATION - 1e-9:
        sim.step(0.0, 0.01)
        now, _ = sim.get_state()
        creep = max(creep, float(np.hypot(*(now[1] * np.array([np.sin(now[2]), np.cos(now[2])]) - centre))))
    ours = {"creep": creep, "penetration": abs(sim.gap())}
    peer = MujocoBall(Params(), plate, FRICTION)
    peer.place(q[1], q[2])
    creep, depth = 0.0, 0.0
    for _ in range(round(DURATION / peer.model.opt.timestep)):
        peer.step()
        creep, depth = max(creep, float(np.hypot(*(peer.centre - centre)))), max(depth, peer.penetration)
    return {"ours": ours, "mujoco": {"creep": creep, "penetration": depth}}


def speed(repeats: int = 3) -> dict[str, float]:
    """Simulated seconds per wall second of the rolling scenario in 10 ms calls (best of
    ``repeats`` runs of 10 s each)."""
    plate = Plate.butterfly()
    sim = _ours(plate)
    q, qd = sim.rest_state(0.3)
    peer = MujocoBall(Params(), plate, FRICTION)
    substeps = round(0.01 / peer.model.opt.timestep)
    best = {"ours": 0.0, "mujoco": 0.0}
    for _ in range(repeats):
        sim.set_state(q, qd)
        start = time.perf_counter()
        for _ in range(round(DURATION / 0.01)):
            sim.step(0.0, 0.01)
        best["ours"] = max(best["ours"], DURATION / (time.perf_counter() - start))
        peer.place(q[1], q[2])
        start = time.perf_counter()
        for _ in range(round(DURATION / 0.01)):
            peer.step(substeps)
        best["mujoco"] = max(best["mujoco"], DURATION / (time.perf_counter() - start))
    return best


def table() -> dict[str, Any]:
    """All scenarios and the speed."""
    return {"circle": circle(), "rolling": rolling(), "rest": rest(), "speed": speed()}
