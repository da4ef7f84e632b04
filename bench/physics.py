"""Physics side by side with MuJoCo: the same planar scenarios in ours and in each MuJoCo build
of :data:`butterfly_gym.mujoco_peer.BUILDS`, each engine judged against an independent
reference (an analytic result or a conservation law), never against the other or against ours
at other settings.

- circle: the ball starts at rest 0.1 rad from the top of a circular plate (radius 0.1 m).
  Frictionless, it leaves where ``cos a = 2 cos a0 / 3`` (the point mass's analytic answer);
  with friction coefficient 1 it slips first and has no closed form, so only its losses of
  contact before it leaves are counted (the reference: one).
- rolling: the ball rolls in the butterfly's waist from rest at varphi = 0.3 rad for 10 s; the
  energy drift (as a fraction of the oscillation's energy; reference: no drift, nothing
  dissipates), deepest penetration (reference: none), contact losses (reference: none).
- rest: the ball lies at rest in the waist for 10 s; creep and penetration (reference: none).
- impact: the ball falls from rest 5 mm above its rest position at varphi = 0.3 rad onto the
  butterfly, restitution 0, and rolls on for 2 s; deepest penetration (reference: none).

The frame free on its bearing has no independent reference here (left to itself it drops the
ball): ``python -m butterfly_gym.validate --engine mujoco`` judges both engines with the frame
free against the real robot's logs instead.

Speed: simulated seconds per wall second over each scenario in 10 ms calls (the env's control
period): ``Simulator.step`` against ``mj_step(nstep=...)``, best of three runs, nothing
recorded while timing. The frame is held still (velocity drive at zero in ours, the plate fixed
in MuJoCo's).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from butterfly_gym._native import Params, Plate, Simulator
from butterfly_gym.mujoco_peer import BUILDS, VARIANTS, Build, MujocoBall

#: Friction coefficient of the held-frame comparisons (MuJoCo's default; ours divided by the
#: groove factor so that both bound friction by 1 times the in-plane normal force).
FRICTION = 1.0
#: Duration of the rolling and rest scenarios [s].
DURATION = 10.0
#: Duration of the impact scenario [s] and the drop height [m].
IMPACT_DURATION, DROP = 2.0, 5e-3
#: Start of the circle scenario [rad from the top].
CIRCLE_START = 0.1
#: Control period of every call [s].
PERIOD = 0.01
#: Start of the rolling and impact scenarios [rad of varphi].
WAIST_START = 0.3


def _params(friction: float, **changes: Any) -> Params:
    p = Params(**changes)
    mu = friction / p.groove_factor
    return p.replace(friction_static=mu, friction_kinetic=mu)


def _ours(plate: Plate, friction: float = FRICTION, **changes: Any) -> Simulator:
    changes.setdefault("frame_drive", "velocity")
    return Simulator(_params(friction, **changes), plate)


def _world(q) -> np.ndarray:
    """Ball centre in the world (x, z) [m] and the frame angle [rad]."""
    angle = q[2] - q[0]
    return np.array([q[1] * np.sin(angle), q[1] * np.cos(angle), q[0]])


def _time_ours(sim: Simulator, calls: int) -> float:
    """Wall time [s] of ``calls`` steps of 10 ms at zero torque."""
    start = time.perf_counter()
    for _ in range(calls):
        sim.step(0.0, PERIOD)
    return time.perf_counter() - start


def _time_mujoco(peer: MujocoBall, calls: int) -> float:
    steps = peer.steps_per(PERIOD)
    start = time.perf_counter()
    for _ in range(calls):
        peer.step(steps)
    return time.perf_counter() - start


def _mujoco_rows(scenario, builds: tuple[Build, ...]) -> dict[str, Any]:
    return {build.label: scenario(build) for build in builds}


def _speed(run_ours, run_peer, duration: float, builds: tuple[Build, ...], repeats: int = 3) -> dict[str, float]:
    """Simulated seconds per wall second (best of ``repeats``) of ours and of each build, where
    ``run_ours()`` and ``run_peer(build)`` return the wall time of one run of ``duration`` [s]."""
    best = {"ours": duration / min(run_ours() for _ in range(repeats))}
    for build in builds:
        best[build.label] = duration / min(run_peer(build) for _ in range(repeats))
    return best


def _separation_ours(plate: Plate, friction: float) -> dict[str, Any]:
    sim = _ours(plate, friction)
    sim.set_state(*sim.rest_state(CIRCLE_START))
    while sim.time < 2.0 and "lift_off" not in [e[1] for e in sim.last_events]:
        sim.step(0.0, PERIOD)
    lift = next(e for e in sim.last_events if e[1] == "lift_off")
    return {"angle": float(lift[2][2]), "contact_losses": sim.event_counts["lift_off"]}


def _separation_mujoco(plate: Plate, friction: float, build: Build) -> dict[str, Any]:
    """Where MuJoCo's ball left the circle: its last loss of contact before it is 1 mm off."""
    p = Params()
    q, _ = _ours(plate).rest_state(CIRCLE_START)
    peer = MujocoBall(p, plate, friction, build)
    peer.place(q[1], q[2])
    losses, angle, was = 0, None, peer.touching
    while np.hypot(*peer.centre) - 0.1 - p.effective_radius < 1e-3 and peer.data.time < 2.0:
        peer.step()
        if was and not peer.touching:
            losses, angle = losses + 1, float(np.arctan2(*peer.centre))
        was = peer.touching
    return {"angle": angle, "contact_losses": losses}


def circle(builds: tuple[Build, ...] = BUILDS) -> dict[str, Any]:
    """Separation angle [rad] of the frictionless ball against the analytic
    ``acos(2 cos a0 / 3)``, and contact losses up to separation with and without friction."""
    plate = Plate.circle(0.1)
    results: dict[str, Any] = {"analytic, frictionless": float(np.arccos(2.0 * np.cos(CIRCLE_START) / 3.0))}
    for label, friction in (("frictionless", 0.0), ("friction 1", FRICTION)):
        results[label] = {"ours": _separation_ours(plate, friction),
                          "mujoco": _mujoco_rows(lambda b, f=friction: _separation_mujoco(plate, f, b), builds)}
    return results


def _waist_energy_run(step, energy, calls: int, substeps: int) -> tuple[float, float]:
    """Largest energy drift [J] over ``calls`` calls of ``substeps`` steps, and the deepest
    penetration the ``step`` function reports [m]."""
    e0, drift, depth = energy(), 0.0, 0.0
    for _ in range(calls):
        for _ in range(substeps):
            depth = max(depth, step())
            drift = max(drift, abs(energy() - e0))
    return drift, depth


def rolling(builds: tuple[Build, ...] = BUILDS) -> dict[str, Any]:
    """Energy drift (a fraction of the oscillation's energy), penetration [m] and contact
    losses of the ball released at rest at varphi = 0.3 rad in the waist, the frame held, for
    10 s; and the speeds."""
    plate = Plate.butterfly()
    sim = _ours(plate)
    q, qd = sim.rest_state(WAIST_START)
    rest_energy = Params().ball_mass * Params().gravity * sim.rest_state(0.0)[0][1]
    calls = round(DURATION / PERIOD)
    sim.set_state(q, qd)

    def step_ours() -> float:
        sim.step(0.0, PERIOD)
        return max(0.0, -sim.gap())

    e0 = sim.energy()
    drift, depth = _waist_energy_run(step_ours, sim.energy, calls, 1)
    ours = {"energy_drift": drift / (e0 - rest_energy), "penetration": depth,
            "contact_losses": sim.event_counts["lift_off"], "slip_starts": sim.event_counts["slip_start"]}

    def peer_of(build: Build) -> MujocoBall:
        peer = MujocoBall(Params(), plate, FRICTION, build)
        peer.place(q[1], q[2])
        return peer

    def peer_run(build: Build) -> dict[str, Any]:
        peer = peer_of(build)
        losses, was = 0, peer.touching

        def step_peer() -> float:
            nonlocal losses, was
            peer.step()
            losses += was and not peer.touching
            was = peer.touching
            return peer.penetration

        e0 = peer.energy
        drift, depth = _waist_energy_run(step_peer, lambda: peer.energy, calls, peer.steps_per(PERIOD))
        return {"energy_drift": drift / (e0 - rest_energy), "penetration": depth, "contact_losses": losses}

    def run_ours() -> float:
        sim.set_state(q, qd)
        return _time_ours(sim, calls)

    speed = _speed(run_ours, lambda build: _time_mujoco(peer_of(build), calls), DURATION, builds)
    return {"ours": ours, "mujoco": _mujoco_rows(peer_run, builds), "speed": speed}


def rest(builds: tuple[Build, ...] = BUILDS) -> dict[str, Any]:
    """Creep [m] and penetration [m] of the ball lying in the waist for 10 s."""
    plate = Plate.butterfly()
    sim = _ours(plate)
    q, qd = sim.rest_state(0.0)
    centre = _world(q)[:2]
    sim.set_state(q, qd)
    creep, depth = 0.0, 0.0
    for _ in range(round(DURATION / PERIOD)):
        sim.step(0.0, PERIOD)
        creep = max(creep, float(np.hypot(*(_world(sim.state()[0])[:2] - centre))))
        depth = max(depth, -sim.gap())
    ours = {"creep": creep, "penetration": depth}

    def peer_run(build: Build) -> dict[str, Any]:
        peer = MujocoBall(Params(), plate, FRICTION, build)
        peer.place(q[1], q[2])
        creep, depth = 0.0, 0.0
        for _ in range(round(DURATION / peer.model.opt.timestep)):
            peer.step()
            creep, depth = max(creep, float(np.hypot(*(peer.centre - centre)))), max(depth, peer.penetration)
        return {"creep": creep, "penetration": depth}

    return {"ours": ours, "mujoco": _mujoco_rows(peer_run, builds)}


def impact(builds: tuple[Build, ...] = BUILDS) -> dict[str, Any]:
    """Penetration [m] and impacts of the ball dropped onto the butterfly, and the speeds."""
    plate = Plate.butterfly()
    q, _ = _ours(plate).rest_state(WAIST_START)
    x, z = _world(q)[:2] + (0.0, DROP)
    start = (np.array([0.0, np.hypot(x, z), np.arctan2(x, z), 0.0]), np.zeros(4))
    calls = round(IMPACT_DURATION / PERIOD)

    def ours_sim() -> Simulator:
        sim = _ours(plate, restitution=0.0)
        sim.set_state(*start)
        return sim

    sim, depth = ours_sim(), 0.0
    for _ in range(calls):
        sim.step(0.0, PERIOD)
        depth = max(depth, -sim.gap())
    ours = {"impacts": sim.event_counts["impact"], "penetration": depth}

    def peer(build: Build) -> MujocoBall:
        mj = MujocoBall(Params(), plate, FRICTION, build)
        mj.set_state(*start)
        return mj

    def peer_run(build: Build) -> dict[str, Any]:
        mj, depth = peer(build), 0.0
        for _ in range(calls * mj.steps_per(PERIOD)):
            mj.step()
            depth = max(depth, mj.penetration)
        return {"penetration": depth}

    speed = _speed(lambda: _time_ours(ours_sim(), calls), lambda build: _time_mujoco(peer(build), calls), IMPACT_DURATION, builds)
    return {"ours": ours, "mujoco": _mujoco_rows(peer_run, builds), "speed": speed}


def table(builds: tuple[Build, ...] = BUILDS) -> dict[str, Any]:
    """All scenarios and their speeds, MuJoCo as each of ``builds``."""
    return {"circle": circle(builds), "rolling": rolling(builds), "rest": rest(builds), "impact": impact(builds)}


def tuning_lines() -> list[str]:
    """What each setting of the tuned MuJoCo build is worth (:data:`VARIANTS`), one row each."""
    r = table(VARIANTS)
    analytic = r["circle"]["analytic, frictionless"]
    lines = ["| build | circle, frictionless: separation error [rad] / losses | rolling: energy lost / penetration [m] | "
             "rolling: sim s per wall s |", "|---|---|---|---|"]
    for b in VARIANTS:
        c = r["circle"]["frictionless"]["mujoco"][b.label]
        lines.append(f"| {b.label} | {c['angle'] - analytic:+.4f} / {c['contact_losses']} | "
                     f"{r['rolling']['mujoco'][b.label]['energy_drift']:.2f} / {r['rolling']['mujoco'][b.label]['penetration']:.1e} | "
                     f"{r['rolling']['speed'][b.label]:,.0f} |")
    return lines


if __name__ == "__main__":
    print("\n".join(tuning_lines()))
