"""Physics side by side with MuJoCo: the same planar scenarios in ours and in each MuJoCo build
of :data:`butterfly_gym.bench.mujoco_peer.BUILDS`.

- circle: the ball starts at rest 0.1 rad from the top of a circular plate (radius 0.1 m),
  friction coefficient 1 (it slips before it leaves); where it leaves the plate, how often
  contact switched off before, and the ball centre's deviation up to there.
- rolling: the ball rolls in the butterfly's waist from rest at varphi = 0.3 rad for 10 s;
  energy drift (as a fraction of the oscillation's energy), deepest penetration, contact losses.
- rest: the ball lies at rest in the waist for 10 s; creep and penetration.
- impact: the ball falls from rest 5 mm above its rest position at varphi = 0.3 rad onto the
  butterfly, restitution 0 (MuJoCo's soft contact has no restitution coefficient; with damping
  ratio 1 it is close to plastic), and rolls on for 2 s.
- free frame: the frame turns on its bearing (inertia, Coulomb friction 0.002 N m) under the
  motor torques a trained policy applied (``tests/data/policy_seed*.csv``: 3 sequences of 1.5 s,
  replayed open loop from their start states); friction 0.4 static and kinetic, restitution 0.

Deviations are the largest distance [m] of the ball centre (in the world, sampled every 10 ms)
from a reference run of ours at refined settings (``Params(time_step=1e-4, tolerance=1e-12)``,
which the accuracy tests check against analytic solutions). Speed: simulated seconds per wall
second over each scenario in 10 ms calls (the env's control period): ``Simulator.step`` against
``mj_step(nstep=...)``, best of three runs, nothing recorded while timing. The frame is held still but in the free-frame
scenario (velocity drive at zero in ours, the plate fixed in MuJoCo's).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from butterfly_gym._native import Params, Plate, Simulator
from butterfly_gym.bench.mujoco_peer import BUILDS, VARIANTS, Build, MujocoBall

#: Friction coefficient of the held-frame comparisons (MuJoCo's default; ours divided by the
#: groove factor so that both bound friction by 1 times the in-plane normal force).
FRICTION = 1.0
#: Friction coefficient of the free-frame scenario (ours static and kinetic).
FREE_FRAME_FRICTION = 0.4
#: Duration of the rolling and rest scenarios [s].
DURATION = 10.0
#: Duration of the impact scenario [s] and the drop height [m].
IMPACT_DURATION, DROP = 2.0, 5e-3
#: Start of the circle scenario [rad from the top].
CIRCLE_START = 0.1
#: Control period of every call [s].
PERIOD = 0.01
#: The refined settings of the reference runs.
REFINED = {"time_step": 1e-4, "tolerance": 1e-12}
#: Recorded policy torque sequences (start state, then one torque per 10 ms).
POLICY_DATA = Path(__file__).resolve().parents[3] / "crates" / "butterfly-core" / "tests" / "data"


def _params(friction: float, refined: bool = False, **changes: Any) -> Params:
    p = Params(**changes, **(REFINED if refined else {}))
    mu = friction / p.groove_factor
    return p.replace(friction_static=mu, friction_kinetic=mu)


def _ours(plate: Plate, friction: float = FRICTION, refined: bool = False, **changes: Any) -> Simulator:
    return Simulator(_params(friction, refined, frame_drive="velocity", **changes), plate)


def _world(q) -> np.ndarray:
    """Ball centre in the world (x, z) [m] and the frame angle [rad]."""
    angle = q[2] - q[0]
    return np.array([q[1] * np.sin(angle), q[1] * np.cos(angle), q[0]])


def _track_ours(sim: Simulator, commands, record: bool = True) -> tuple[np.ndarray, float]:
    """World track after each 10 ms call with the given commands (when ``record``): ball centre
    (x, z) [m], frame angle [rad] and gap [m]; and the wall time [s] (of the calls alone when
    not recording)."""
    rows = []
    start = time.perf_counter()
    for u in commands:
        sim.step(u, PERIOD)
        if record:
            rows.append([*_world(sim.get_state()[0]), sim.gap()])
    return np.array(rows), time.perf_counter() - start


def _track_mujoco(peer: MujocoBall, commands, record: bool = True) -> tuple[np.ndarray, float]:
    rows = []
    steps = peer.steps_per(PERIOD)
    start = time.perf_counter()
    for u in commands:
        peer.step(steps, u)
        if record:
            rows.append([*peer.centre, peer.frame_angle])
    return np.array(rows), time.perf_counter() - start


def _deviation(track: np.ndarray, reference: np.ndarray) -> float:
    return float(np.max(np.hypot(*(track[:, :2] - reference[:, :2]).T)))


def _mujoco_rows(scenario, builds: tuple[Build, ...]) -> dict[str, Any]:
    return {build.label: scenario(build) for build in builds}


def circle(builds: tuple[Build, ...] = BUILDS) -> dict[str, Any]:
    """Separation angle [rad], contact losses before it and deviation up to it, ours (friction 1,
    and rolling without slip, whose analytic answer is ``acos(2 cos a0 / (3 + k))``) and
    MuJoCo's builds."""
    plate = Plate.circle(0.1)
    results: dict[str, Any] = {}
    tracks = {}
    for label, friction, refined in (("ours", FRICTION, False), ("reference", FRICTION, True), ("ours, no slip", 1e6, False)):
        sim = _ours(plate, friction, refined)
        sim.set_state(*sim.rest_state(CIRCLE_START))
        rows = []
        while sim.time < 2.0 and "lift_off" not in [e[1] for e in sim.last_events]:
            sim.step(0.0, PERIOD)
            rows.append(_world(sim.get_state()[0]))
        lift = next(e for e in sim.last_events if e[1] == "lift_off")
        tracks[label] = np.array(rows)
        results[label] = {"angle": float(lift[2][2]), "contact_losses": sim.event_counts["lift_off"],
                          "slip_starts": sim.event_counts["slip_start"]}
    reference = tracks["reference"]
    results["ours"]["deviation"] = _deviation(tracks["ours"], reference)
    p = Params()
    results["analytic, no slip"] = float(np.arccos(2.0 * np.cos(CIRCLE_START) / (3.0 + p.inertia_ratio)))
    q, _ = _ours(plate).rest_state(CIRCLE_START)

    def peer_run(build: Build) -> dict[str, Any]:
        peer = MujocoBall(p, plate, FRICTION, build)
        peer.place(q[1], q[2])
        steps = peer.steps_per(PERIOD)
        losses, angle, was, rows = 0, None, peer.touching, []
        # separated once the ball is 1 mm off the circle; it left at the last loss of contact
        while np.hypot(*peer.centre) - 0.1 - p.effective_radius < 1e-3 and peer.data.time < 2.0:
            for _ in range(steps):
                peer.step()
                if was and not peer.touching:
                    losses, angle = losses + 1, float(np.arctan2(*peer.centre))
                was = peer.touching
            rows.append(peer.centre)
        n = min(len(rows), len(reference))
        return {"angle": angle, "contact_losses": losses, "deviation": _deviation(np.array(rows[:n]), reference[:n])}

    results["mujoco"] = _mujoco_rows(peer_run, builds)
    return results


def rolling(builds: tuple[Build, ...] = BUILDS) -> dict[str, Any]:
    """Energy drift, penetration [m], contact losses and deviation over 10 s in the waist."""
    plate = Plate.butterfly()
    sim = _ours(plate)
    q, qd = sim.rest_state(0.3)
    rest_energy = Params().ball_mass * Params().gravity * sim.rest_state(0.0)[0][1]
    calls = round(DURATION / PERIOD)
    reference_sim = _ours(plate, refined=True)
    reference_sim.set_state(q, qd)
    reference, _ = _track_ours(reference_sim, np.zeros(calls))
    sim.set_state(q, qd)
    e0, drift, gap, rows = sim.energy(), 0.0, 0.0, []
    for _ in range(calls):
        sim.step(0.0, PERIOD)
        drift, gap = max(drift, abs(sim.energy() - e0)), max(gap, abs(sim.gap()))
        rows.append(_world(sim.get_state()[0]))
    ours = {
        "energy_drift": drift / (e0 - rest_energy),
        "penetration": gap,
        "contact_losses": sim.event_counts["lift_off"],
        "slip_starts": sim.event_counts["slip_start"],
        "deviation": _deviation(np.array(rows), reference),
    }

    def peer_run(build: Build) -> dict[str, Any]:
        peer = MujocoBall(Params(), plate, FRICTION, build)
        peer.place(q[1], q[2])
        e0, drift, depth, losses, was, rows = peer.energy, 0.0, 0.0, 0, peer.touching, []
        for _ in range(calls):
            for _ in range(peer.steps_per(PERIOD)):
                peer.step()
                drift, depth = max(drift, abs(peer.energy - e0)), max(depth, peer.penetration)
                losses += was and not peer.touching
                was = peer.touching
            rows.append(peer.centre)
        return {"energy_drift": drift / (e0 - rest_energy), "penetration": depth, "contact_losses": losses,
                "deviation": _deviation(np.array(rows), reference)}

    return {"ours": ours, "mujoco": _mujoco_rows(peer_run, builds)}


def rest(builds: tuple[Build, ...] = BUILDS) -> dict[str, Any]:
    """Creep [m] and penetration [m] of the ball lying in the waist for 10 s."""
    plate = Plate.butterfly()
    sim = _ours(plate)
    q, qd = sim.rest_state(0.0)
    centre = _world(q)[:2]
    calls = round(DURATION / PERIOD)
    sim.set_state(q, qd)
    track, _ = _track_ours(sim, np.zeros(calls))
    ours = {"creep": float(np.max(np.hypot(*(track[:, :2] - centre).T))), "penetration": abs(sim.gap())}

    def peer_run(build: Build) -> dict[str, Any]:
        peer = MujocoBall(Params(), plate, FRICTION, build)
        peer.place(q[1], q[2])
        creep, depth = 0.0, 0.0
        for _ in range(round(DURATION / peer.model.opt.timestep)):
            peer.step()
            creep, depth = max(creep, float(np.hypot(*(peer.centre - centre)))), max(depth, peer.penetration)
        return {"creep": creep, "penetration": depth}

    return {"ours": ours, "mujoco": _mujoco_rows(peer_run, builds)}


def _speed(run_ours, run_peer, duration: float, builds: tuple[Build, ...], repeats: int = 3) -> dict[str, float]:
    """Simulated seconds per wall second (best of ``repeats``) of ours and of each build, where
    ``run_ours()`` and ``run_peer(build)`` return the wall time of one run of ``duration`` [s]."""
    best = {"ours": duration / min(run_ours() for _ in range(repeats))}
    for build in builds:
        best[build.label] = duration / min(run_peer(build) for _ in range(repeats))
    return best


def impact(builds: tuple[Build, ...] = BUILDS) -> dict[str, Any]:
    """Deviation [m], penetration [m] and impacts of the ball dropped onto the butterfly."""
    plate = Plate.butterfly()
    q, _ = _ours(plate).rest_state(0.3)
    x, z = _world(q)[:2] + (0.0, DROP)
    start = (np.array([0.0, np.hypot(x, z), np.arctan2(x, z), 0.0]), np.zeros(4))
    calls = np.zeros(round(IMPACT_DURATION / PERIOD))

    def run_ours(refined: bool = False, record: bool = True) -> tuple[Simulator, np.ndarray, float]:
        sim = _ours(plate, refined=refined, restitution=0.0)
        sim.set_state(*start)
        return (sim, *_track_ours(sim, calls, record))

    _, reference, _ = run_ours(True)
    sim, track, _ = run_ours()
    ours = {"deviation": _deviation(track, reference), "impacts": sim.event_counts["impact"],
            "penetration": max(0.0, float(-track[:, 3].min()))}

    def peer(build: Build) -> MujocoBall:
        mj = MujocoBall(Params(), plate, FRICTION, build)
        mj.set_state(*start)
        return mj

    def peer_run(build: Build) -> dict[str, Any]:
        mj, rows, depth = peer(build), [], 0.0
        for _ in calls:
            for _ in range(mj.steps_per(PERIOD)):
                mj.step()
                depth = max(depth, mj.penetration)
            rows.append(mj.centre)
        return {"deviation": _deviation(np.array(rows), reference), "penetration": depth}

    speed = _speed(lambda: run_ours(record=False)[2], lambda build: _track_mujoco(peer(build), calls, False)[1], IMPACT_DURATION, builds)
    return {"ours": ours, "mujoco": _mujoco_rows(peer_run, builds), "speed": speed}


def policy_sequences() -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The recorded policy runs: ``(q0, qd0, torques)`` each."""
    files = sorted(POLICY_DATA.glob("policy_seed*.csv"))
    if not files:
        raise FileNotFoundError(f"no policy torque sequences in {POLICY_DATA} (the free-frame scenario runs from the repository)")
    runs = []
    for path in files:
        rows = [line for line in path.read_text().splitlines() if line and not line.startswith("#")]
        state = np.array(rows[0].split(","), dtype=float)
        runs.append((state[:4], state[4:], np.array(rows[1:], dtype=float)))
    return runs


def free_frame(builds: tuple[Build, ...] = BUILDS) -> dict[str, Any]:
    """Largest deviation of the ball centre [m] and of the frame angle [rad] over the recorded
    policy torque sequences, the frame free on its bearing."""
    plate = Plate.butterfly()
    runs = policy_sequences()
    changes = {"restitution": 0.0, "friction_static": FREE_FRAME_FRICTION, "friction_kinetic": FREE_FRAME_FRICTION}

    def ours_sim(q0, qd0, refined: bool = False) -> Simulator:
        sim = Simulator(Params(**changes, **(REFINED if refined else {})), plate)
        sim.set_state(q0, qd0)
        return sim

    def peer(build: Build, q0, qd0) -> MujocoBall:
        mj = MujocoBall(Params(), plate, FREE_FRAME_FRICTION * Params().groove_factor, build, free_frame=True)
        mj.set_state(q0, qd0)
        return mj

    references = [_track_ours(ours_sim(q0, qd0, True), u)[0] for q0, qd0, u in runs]

    # a ball this far from the axis has left the plate
    reach = plate.radius_range[1] + Params().effective_radius + 0.01

    def deviations(track_of) -> dict[str, float]:
        tracks = [track_of(q0, qd0, u) for q0, qd0, u in runs]
        return {"deviation": max(_deviation(t, r) for t, r in zip(tracks, references)),
                "frame_deviation": max(float(np.max(np.abs(t[:, 2] - r[:, 2]))) for t, r in zip(tracks, references)),
                "drops": sum(bool(np.hypot(*t[-1, :2]) > reach) for t in tracks)}

    ours = deviations(lambda q0, qd0, u: _track_ours(ours_sim(q0, qd0), u)[0])
    mujoco = {build.label: deviations(lambda q0, qd0, u, b=build: _track_mujoco(peer(b, q0, qd0), u)[0]) for build in builds}
    duration = sum(len(u) for *_, u in runs) * PERIOD
    speed = _speed(lambda: sum(_track_ours(ours_sim(q0, qd0), u, False)[1] for q0, qd0, u in runs),
                   lambda build: sum(_track_mujoco(peer(build, q0, qd0), u, False)[1] for q0, qd0, u in runs), duration, builds)
    return {"ours": ours, "mujoco": mujoco, "speed": speed}


def speed(builds: tuple[Build, ...] = BUILDS) -> dict[str, float]:
    """Simulated seconds per wall second of the rolling scenario in 10 ms calls."""
    plate = Plate.butterfly()
    sim = _ours(plate)
    q, qd = sim.rest_state(0.3)
    calls = np.zeros(round(DURATION / PERIOD))

    def run_ours() -> float:
        sim.set_state(q, qd)
        return _track_ours(sim, calls, False)[1]

    def run_peer(build: Build) -> float:
        peer = MujocoBall(Params(), plate, FRICTION, build)
        peer.place(q[1], q[2])
        return _track_mujoco(peer, calls, False)[1]

    return _speed(run_ours, run_peer, DURATION, builds)


def table(builds: tuple[Build, ...] = BUILDS) -> dict[str, Any]:
    """All scenarios and the speeds, MuJoCo as each of ``builds``."""
    return {"circle": circle(builds), "rolling": rolling(builds), "rest": rest(builds), "impact": impact(builds),
            "free_frame": free_frame(builds), "speed": speed(builds)}


def tuning_lines() -> list[str]:
    """What each setting of the tuned MuJoCo build is worth (:data:`VARIANTS`), one row each."""
    r = table(VARIANTS)
    lines = ["| build | circle: separation [rad] / losses | rolling: energy lost | impact: deviation [m] | "
             "free frame: deviation [m] / drops of 3 | free frame: sim s per wall s |", "|---|---|---|---|---|---|"]
    for b in VARIANTS:
        c, f = r["circle"]["mujoco"][b.label], r["free_frame"]["mujoco"][b.label]
        lines.append(f"| {b.label} | {c['angle']:.4f} / {c['contact_losses']} | {r['rolling']['mujoco'][b.label]['energy_drift']:.2f} | "
                     f"{r['impact']['mujoco'][b.label]['deviation']:.1e} | {f['deviation']:.1e} / {f['drops']} | "
                     f"{r['free_frame']['speed'][b.label]:,.0f} |")
    return lines


if __name__ == "__main__":
    print("\n".join(tuning_lines()))
