"""Evaluate a saved PPO policy or a named controller on ButterflyRoll-v0.

    python train/evaluate.py --policy runs/ppo_default [--episodes 100] [--out DIR] [env options]
    python train/evaluate.py --controller classical|transverse_lqr|zero|random [--episodes 100] [--out DIR]
    python train/evaluate.py --policy models/ppo_default --corners      # the table of physics corners
    python train/evaluate.py --policy models/ppo_default --joint-corners [--seed 2000000]  # 24 joint corners
    python train/evaluate.py --policy models/ppo_default --curves       # robustness curves (PNG)
    python train/evaluate.py --controller transverse_lqr --corners --sensors [--calibrated ntnu-2021]
    python train/evaluate.py --policy models/ppo_default --gait-log LOG.csv   # the gait beside a robot log's
    python train/evaluate.py --policy runs/ppo_command --commands     # each commanded pace held

Runs episodes on seeds 1_000_000 + i (never used in training or validation), prints one markdown
table row (success, laps, half-lap time, drops, torques, time slipping and in flight, impacts per
lap, seconds per frame revolution), writes ``DIR/results.json``, plots of one episode
(``trajectory.png``: theta, R_c, varphi, psi with contact modes shaded; ``phase.png``), the gait
of every episode against the real robot's envelope (``gait.png``), the learning curve when the
policy folder has one and a GIF of one episode. Success: at least 3 laps (2 pi each of progress
in varphi) within the episode and no drop. ``--robot`` evaluates under the robot distribution
(``domain_randomization="robot"``); ``--corners`` and ``--curves`` vary one physical quantity at
a time (``corners.json``, ``curves.json`` and ``curve_<name>.png``), ``--joint-corners`` holds the
hardest ones at their ends together (``joint_corners.json``); ``--seed`` moves their episodes to
other seeds (the validation seeds 2_000_000 + i to choose between models). ``--sensors`` runs
every table on the sensor observation (controllers through the estimator), ``--calibrated ROBOT``
on a calibrated robot (a preset or robot file; with ``--corners`` its own corners,
:func:`calibrated_corners`); with ``--sensors`` the corners' delay and noise are the camera's
(:func:`sensor_corners`); a controller's estimator takes the nominal sensors, each episode's own
with ``--known-sensors``, or with ``--distribution-sensors`` those of the robot distribution,
none told (its latency learned). ``--gait-log LOG...`` draws ``gait_log.png``: the ball's speed and
the torque against varphi beside the real robot's in its logs. Controllers act on the env's
observation, never on the true state.
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path
from typing import Any

import numpy as np

from butterfly_gym import MAX_EPISODE_STEPS, TASK_DEFAULTS, Params, plates
from butterfly_gym.randomization import CALIBRATED_SPREAD, ROBOT_RANGES
from butterfly_gym.robot import as_robot
from evaluation import (
    KNOWN_LATENCY_ERROR,
    ROBOT_ENVELOPE,
    STRESS,
    TEST_SEED,
    VALIDATION_SEED,
    ControllerAgent,
    PolicyAgent,
    run_episodes,
    summarize,
)

HEADER = ("| agent | episodes | success | clean success | laps/episode | half lap [s] | drops | mean abs u [N m] | max abs u [N m] "
          "| time slipping | time in flight | impacts/lap | s per frame turn |")
SEPARATOR = "|---" * (HEADER.count("|") - 1) + "|"


#: The robot distribution's frame inertia range [kg m^2], its lowest friction coefficient and its
#: longest sensing delay [control steps]: the ends the corners hold.
INERTIA_RANGE = ROBOT_RANGES["frame_inertia"]
LOWEST_FRICTION = ROBOT_RANGES["friction_kinetic"][0]
LONGEST_DELAY = ROBOT_RANGES["latency"][1]


def low_friction_delayed(frame_inertia: float) -> dict[str, Any]:
    """Env arguments of the robot at frame inertia ``frame_inertia`` [kg m^2] with the lowest
    friction of the ranges (static and kinetic) and its longest sensing delay."""
    return {"params": Params(frame_inertia=frame_inertia, friction_static=LOWEST_FRICTION, friction_kinetic=LOWEST_FRICTION),
            "latency": LONGEST_DELAY}


def _low_friction_delayed_corner(frame_inertia: float) -> tuple[str, dict[str, Any]]:
    exponent = f"{frame_inertia:.1e}".replace("e-0", "e-")
    return (f"frame inertia {exponent}, friction {LOWEST_FRICTION:g} / {LOWEST_FRICTION:g}, latency {LONGEST_DELAY}",
            low_friction_delayed(frame_inertia))


#: Physics corners of the robust-learning goal: (label, env arguments).
CORNERS = [
    ("default env", {}),
    ("frame inertia 8.8e-4 kg m^2 (identified)", {"params": Params(frame_inertia=8.8e-4)}),
    ("frame inertia 1.581e-3 kg m^2 (literature)", {"params": Params(frame_inertia=1.581e-3)}),
    ("measured outline", {"plate": plates.Measured()}),
    ("friction 0.3 static / 0.25 kinetic", {"params": Params(friction_static=0.3, friction_kinetic=0.25)}),
    ("latency 1 step", {"latency": 1}),
    ("latency 2 steps", {"latency": 2}),
    ("observation noise x2", {"observation_noise": 2.0}),
    *(_low_friction_delayed_corner(inertia) for inertia in INERTIA_RANGE),
    ("robot distribution", {"domain_randomization": "robot"}),
    ("stress: robot distribution, latency 2, friction 0.2-0.4 / 0.2-0.3", STRESS),
]


def sensor_corners() -> list[tuple[str, dict[str, Any]]]:
    """:data:`CORNERS` for the sensor observation: a sensing delay of ``k`` steps becomes a camera
    ``1 + 0.25 k`` times as late (34 and 40 ms), observation noise the camera's noise at 0.2 mm
    (the exact-state observation's delay and noise do not reach the sensors)."""
    late = TASK_DEFAULTS["camera_latency"]
    cases = []
    for label, kwargs in CORNERS:
        kwargs = dict(kwargs)
        steps = kwargs.pop("latency", 0)
        if steps:
            kwargs["camera_latency"] = late * (1 + 0.25 * steps)
            label = re.sub(rf"latency {steps}( steps?)?", f"camera latency {1000 * kwargs['camera_latency']:.0f} ms", label)
        if kwargs.pop("observation_noise", 0.0):
            kwargs["camera_noise"] = 2e-4
            label = "camera noise 0.2 mm"
        ranges = dict(kwargs.get("robot_ranges", {}))
        if ranges.pop("latency", None) is not None:
            ranges["camera_latency"] = (1.5, 1.5)
            kwargs["robot_ranges"] = ranges
            label = label.replace("latency 2", "camera latency x1.5")
        cases.append((label, kwargs))
    return cases


def joint_corners() -> list[tuple[str, dict[str, Any]]]:
    """The robot distribution with its hardest quantities held together at their ends: frame
    inertia 7.5e-4 or 1.8e-3 kg m^2, static / kinetic friction 0.2 / 0.2, 1.0 / 0.2 or 1.0 / 1.0,
    a sensing delay of 0 or 2 steps, observation noise 0 or 2 (24 corners; the rest drawn)."""
    corners = []
    for inertia in INERTIA_RANGE:
        for static, kinetic in ((0.2, 0.2), (1.0, 0.2), (1.0, 1.0)):
            for latency in (0, 2):
                for noise in (0.0, 2.0):
                    ranges = {"frame_inertia": (inertia, inertia), "friction_static": (static, static),
                              "friction_kinetic": (kinetic, kinetic), "latency": (latency, latency),
                              "observation_noise": (noise, noise)}
                    corners.append((f"inertia {inertia:.1e}, friction {static} / {kinetic}, delay {latency}, noise {noise:g}",
                                    {"domain_randomization": "robot", "robot_ranges": ranges}))
    return corners


def calibrated_corners(robot: str) -> list[tuple[str, dict[str, Any]]]:
    """A calibrated robot (a preset or robot file), its distribution, and the distribution with
    one quantity held at an end of its range (``randomization.CALIBRATED_SPREAD`` and the
    camera's factors), the rest drawn."""
    spread, inertia = CALIBRATED_SPREAD, as_robot(robot).params.frame_inertia
    base = {"robot": robot}
    dist = {**base, "domain_randomization": "robot"}
    ends: list[tuple[str, dict[str, Any]]] = [
        (f"frame inertia x{f}", {"frame_inertia": (f * inertia, f * inertia)}) for f in spread["frame_inertia"]]
    ends += [(f"ball mass x{f}", {"ball_mass": (f, f)}) for f in spread["ball_mass"]]
    ends += [(f"{name.replace('_', ' ')} x{ROBOT_RANGES[name][1]}", {name: (ROBOT_RANGES[name][1],) * 2})
             for name in ("camera_latency", "camera_noise")]
    ends += [("friction 0.2-0.4 / 0.2-0.3", {"friction_static": (0.2, 0.4), "friction_kinetic": (0.2, 0.3)})]
    return [("calibrated robot", base), ("its distribution", dist)] + [
        (f"distribution, {label}", {**dist, "robot_ranges": ranges}) for label, ranges in ends]


#: The commanded speeds the commanded-pace goals name [rad/s].
COMMAND_SPEEDS = (1.5, 2.5, 4.0, 6.0)


def command_cases(speeds: tuple[float, ...] = COMMAND_SPEEDS) -> list[tuple[str, dict[str, Any]]]:
    """Each commanded speed held for the whole episode, forward and backward."""
    return [(f"command {v:g} rad/s {d}", {"command_speeds": (v, v), "direction": d})
            for v in speeds for d in ("forward", "backward")]


#: Commands that change: a new one (1.5-6 rad/s, either direction) every 5 s of an episode.
SWITCH_CASE = ("commands changing every 5 s", {"command_speeds": (1.5, 6.0), "command_period": 5.0, "direction": "both"})


def command_switch_rows(row: dict[str, Any]) -> list[str]:
    """The table of :data:`SWITCH_CASE`'s row: success and how soon each change was followed."""
    return ["| commands | success | changes | followed within 2 s | median time to follow [s] |", "|---|---|---|---|---|",
            f"| {row['agent']} | {100 * row['success']:.0f}% | {row.get('changes', 0)} | "
            f"{100 * row.get('followed_within_2s', float('nan')):.0f}% | {row.get('median_follow_s', float('nan')):.2f} |"]


def command_speed_rows(rows: list[dict[str, Any]], speeds: tuple[float, ...] = COMMAND_SPEEDS) -> list[str]:
    """The table of :func:`command_cases`' rows: success, the ball's mean speed (pi over the
    mean half-lap time) and its ratio to the command, over the episode (the launch from rest in
    its first half lap) and rolling (the half laps after the first)."""
    lines = ["| command | success | mean speed [rad/s] | speed / command | rolling: speed / command |", "|---|---|---|---|---|"]
    commands = [v for v in speeds for _ in ("forward", "backward")]
    for row, v in zip(rows, commands):
        speed, rolling = (np.pi / row[k] if row[k] > 0 else float("nan") for k in ("half_lap_s", "rolling_half_lap_s"))
        lines.append(f"| {row['agent']} | {100 * row['success']:.0f}% | {speed:.2f} | {speed / v:.2f} | {rolling / v:.2f} |")
    return lines


def curve_cases() -> dict[str, tuple[str, list[tuple[float | str, dict[str, Any]]]]]:
    """Robustness curves: per quantity, its axis label and (value, env arguments) points, the
    rest nominal, all inside the robot distribution's ranges; ``frame_inertia_stress`` at the
    distribution's low-friction, long-delay end (friction 0.2 / 0.2, a 2-step delay)."""
    inertias = np.linspace(*INERTIA_RANGE, 8)
    return {
        "frame_inertia": ("frame inertia [kg m^2]", [(v, {"params": Params(frame_inertia=v)}) for v in inertias]),
        "frame_inertia_stress": ("frame inertia [kg m^2], friction 0.2 / 0.2, 2-step delay",
                                 [(v, low_friction_delayed(v)) for v in inertias]),
        "friction": ("static friction coefficient (kinetic 0.8 of it, at least 0.2)",
                     [(v, {"params": Params(friction_static=v, friction_kinetic=max(0.2, 0.8 * v))})
                      for v in np.linspace(0.2, 1.0, 9)]),
        "restitution": ("restitution", [(v, {"params": Params(restitution=v)}) for v in np.linspace(0.0, 0.8, 9)]),
        "max_torque": ("torque limit [N m]", [(v, {"max_torque": v}) for v in np.linspace(0.09, 0.11, 5)]),
        "outline": ("outline", [("butterfly", {}), ("measured", {"plate": plates.Measured()}),
                                ("robot draws", {"domain_randomization": "robot",
                                                 "robot_ranges": {"frame_inertia": (1.581e-3, 1.581e-3),
                                                                  "friction_static": (0.5, 0.5), "friction_kinetic": (0.4, 0.4),
                                                                  "restitution": (0.5, 0.5), "frame_coulomb": (0.002, 0.002),
                                                                  "ball_mass": (1.0, 1.0), "max_torque": (1.0, 1.0),
                                                                  "observation_noise": (0.0, 0.0), "latency": (0, 0)}})]),
    }


def table_row(row: dict[str, Any]) -> str:
    """The summary as a markdown table row."""
    return (f"| {row['agent']} | {row['episodes']} | {100 * row['success']:.0f}% | {100 * row['clean_success']:.0f}% | "
            f"{row['laps']:.2f} | {row['half_lap_s']:.2f} | "
            f"{100 * row['drop']:.0f}% | {row['mean_abs_u']:.4f} | {row['max_abs_u']:.4f} | {100 * row['slip_fraction']:.1f}% | "
            f"{100 * row['flight_fraction']:.1f}% | {row['impacts_per_lap']:.2f} | {row['frame_revolution_s']:.2f} |")


#: An agent, or the name of one (:func:`make_agent`).
Agent = str | PolicyAgent | ControllerAgent


def make_agent(agent: str, policy: Path | None, latency_error: float | None = None, distribution: bool = False):
    """The saved policy at ``policy`` (``agent`` "ppo") or the named controller (its estimator
    told each episode's sensors, the camera's latency ``latency_error`` [s] late, unless None;
    with ``distribution``, set for the robot distribution's sensors, none told)."""
    if agent == "ppo":
        if policy is None:
            raise ValueError("--policy FOLDER is needed for a PPO evaluation")
        return PolicyAgent(policy)
    return ControllerAgent(agent, latency_error, distribution)


def as_agent(agent: Agent, policy: Path | None):
    """``agent`` itself, or the agent of that name (:func:`make_agent`)."""
    return make_agent(agent, policy) if isinstance(agent, str) else agent


def plots(episodes: list[dict[str, Any]], out: Path, policy: Path | None) -> None:
    """Trajectory, phase portrait, gait against the robot's envelope, learning curve (PNG), GIF."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    episode = episodes[0]
    rows = episode["rows"]
    t = np.array([r[0] for r in rows])
    q = np.array([r[1:5] for r in rows])
    modes = [r[5] for r in rows]
    fig, axes = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    for ax, k, label in zip(axes, range(4), ("theta [rad]", "R_c [m]", "varphi [rad]", "psi [rad]")):
        ax.plot(t, q[:, k], lw=1)
        ax.set_ylabel(label)
        for i, m in enumerate(modes):
            if m != "stick":
                ax.axvspan(t[i] - 0.01, t[i], color="orange" if m == "slip" else "red", alpha=0.3, lw=0)
    axes[-1].set_xlabel("time [s] (shaded: slip orange, flight red)")
    fig.tight_layout()
    fig.savefig(out / "trajectory.png", dpi=100)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(5, 4))
    dvarphi = np.gradient(q[:, 2], t) if len(t) > 1 else np.zeros(len(t))
    ax.plot(np.mod(q[:, 2], 2 * np.pi), dvarphi, ".", ms=1)
    ax.set_xlabel("varphi mod 2 pi [rad]")
    ax.set_ylabel("varphi' [rad/s]")
    fig.tight_layout()
    fig.savefig(out / "phase.png", dpi=100)
    plt.close(fig)
    gait = [("half_lap_s", "half lap [s]"), ("frame_revolution_s", "s per frame revolution"), ("max_abs_u", "max |u| [N m]"),
            ("mean_abs_u", "mean |u| [N m]"), ("slip_fraction", "time slipping"), ("flight_fraction", "time in flight"),
            ("impacts_per_lap", "impacts per lap"), ("laps", "laps in the episode")]
    fig, axes = plt.subplots(2, 4, figsize=(14, 6))
    for ax, (key, label) in zip(axes.flat, gait):
        values = [e[key] for e in episodes if np.isfinite(e[key])]
        if values:
            ax.hist(values, bins=20, color="tab:blue")
        if key in ROBOT_ENVELOPE:
            ax.axvspan(*ROBOT_ENVELOPE[key], color="green", alpha=0.25, label="real robot")
            ax.legend(fontsize=8)
        ax.set_xlabel(label)
    axes[0, 0].set_ylabel("episodes")
    fig.tight_layout()
    fig.savefig(out / "gait.png", dpi=100)
    plt.close(fig)
    curve = None if policy is None else policy / "eval" / "evaluations.npz"
    if curve is not None and curve.exists():
        data = np.load(curve)
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(data["timesteps"], data["results"].mean(axis=1))
        ax.set_xlabel("training env steps")
        ax.set_ylabel("mean validation return")
        fig.tight_layout()
        fig.savefig(out / "learning_curve.png", dpi=100)
        plt.close(fig)
    if episode["frames"]:
        from PIL import Image

        images = [Image.fromarray(f).resize((240, 240)) for f in episode["frames"]]
        images[0].save(out / "episode.gif", save_all=True, append_images=images[1:], duration=40, loop=0)


def gait_against_log(episode: dict[str, Any], logs: list[Path], robot: str, out: Path) -> Path:
    """``gait_log.png``: the ball's speed and the motor torque against varphi, the first
    episode's beside the gait of the real robot's ``logs`` (read with ``robot``'s camera:
    :func:`butterfly_gym.validate.logged_gait`), each mirrored to roll forward."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from butterfly_gym import robot_logs, validate
    from butterfly_gym.robot import as_robot

    logged = validate.logged_gait([s for path in logs for s in robot_logs.load(path)], as_robot(robot))
    rows = episode["rows"]
    t = np.array([r[0] for r in rows])
    varphi = np.array([r[3] for r in rows])
    torque = np.array([r[6] for r in rows])
    rate = np.gradient(varphi, t) if len(t) > 1 else np.zeros(len(t))
    sign = 1.0 if varphi[-1] >= varphi[0] else -1.0
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, ours, theirs, label in ((axes[0], sign * rate, logged["varphi_rate"], "varphi' [rad/s]"),
                                    (axes[1], sign * torque, logged["torque"], "torque [N m]")):
        ax.plot(logged["varphi"], theirs, ".", ms=1.5, color="tab:green", label=f"real robot ({', '.join(p.name for p in logs)})")
        ax.plot(np.mod(sign * varphi, 2 * np.pi), ours, ".", ms=1.5, color="tab:blue", label="this agent, first episode")
        ax.set_xlabel("varphi mod 2 pi [rad] (rolling forward)")
        ax.set_ylabel(label)
    axes[0].legend(fontsize=8, markerscale=6)
    fig.tight_layout()
    fig.savefig(out / "gait_log.png", dpi=100)
    plt.close(fig)
    return out / "gait_log.png"


def evaluate(agent: Agent, episodes: int, out: Path, policy: Path | None = None, env_kwargs: dict[str, Any] | None = None,
             seed: int = TEST_SEED, gait_logs: list[Path] | None = None, log_robot: str = "ntnu-2021") -> dict[str, Any]:
    """Runs the episodes, prints the table row, writes results and pictures into ``out`` (with
    ``gait_logs``, the gait beside the real robot's too: :func:`gait_against_log`). A saved
    policy's task (:func:`policy_task`) is beneath ``env_kwargs``."""
    brain = as_agent(agent, policy)
    kwargs = {**policy_task(brain), **(env_kwargs or {})}
    max_episode_steps = kwargs.pop("max_episode_steps", MAX_EPISODE_STEPS)
    out.mkdir(parents=True, exist_ok=True)
    results = run_episodes(brain, episodes, kwargs, seed=seed, max_episode_steps=max_episode_steps, record=True)
    plots(results, out, policy)
    if gait_logs:
        gait_against_log(results[0], gait_logs, log_robot, out)
    row = summarize(brain.name, results)
    row["env_kwargs"] = {k: repr(v) for k, v in kwargs.items()}
    print(HEADER)
    print(SEPARATOR)
    print(table_row(row))
    for e in results:
        e.pop("rows", None)
        e.pop("frames", None)
    (out / "results.json").write_text(json.dumps({"summary": row, "episodes": results}, indent=2))
    return row


#: The env arguments that say what a policy observes and is asked to do (not the physics): a
#: saved policy is evaluated with its own (:func:`policy_task`) beneath every case's.
TASK_ARGUMENTS = ("observation_mode", "command_speeds", "command_period", "direction", "target_speed")


def policy_task(agent: Any) -> dict[str, Any]:
    """The :data:`TASK_ARGUMENTS` an agent's saved policy was trained with (none for a controller)."""
    kwargs = agent.policy.env_kwargs if isinstance(agent, PolicyAgent) else {}
    return {k: kwargs[k] for k in TASK_ARGUMENTS if k in kwargs}


def corners(agent: Agent, episodes: int, out: Path, policy: Path | None = None, max_episode_steps: int = MAX_EPISODE_STEPS,
            cases: list[tuple[str, dict[str, Any]]] | None = None, seed: int = TEST_SEED,
            name: str = "corners", extra: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """One row per physics corner (``cases``, by default :data:`CORNERS`), episodes seeded
    ``seed + i``, each with the policy's task (:func:`policy_task`) beneath and the env arguments
    ``extra`` above; prints the table (and, over all rows, the mean and the worst success),
    writes ``<name>.json``."""
    brain = as_agent(agent, policy)
    task = policy_task(brain)
    rows = []
    print(HEADER.replace("| agent |", "| physics |"))
    print(SEPARATOR)
    for label, kwargs in CORNERS if cases is None else cases:
        env_kwargs = {**task, **kwargs, **(extra or {})}
        row = summarize(label, run_episodes(brain, episodes, env_kwargs, seed=seed, max_episode_steps=max_episode_steps))
        print(table_row(row))
        rows.append(row)
    success, clean = [r["success"] for r in rows], [r["clean_success"] for r in rows]
    print(f"\nsuccess over the {len(rows)} rows: mean {100 * np.mean(success):.1f}%, worst {100 * min(success):.0f}%; "
          f"clean success: mean {100 * np.mean(clean):.1f}%, worst {100 * min(clean):.0f}%")
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{name}.json").write_text(json.dumps(rows, indent=2))
    return rows


def curves(agent: Agent, episodes: int, out: Path, policy: Path | None = None, max_episode_steps: int = MAX_EPISODE_STEPS,
           extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """Success and mean laps against each quantity of :func:`curve_cases`: one PNG each."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    brain = as_agent(agent, policy)
    out.mkdir(parents=True, exist_ok=True)
    data: dict[str, Any] = {}
    for name, (label, points) in curve_cases().items():
        rows = [summarize(str(v), run_episodes(brain, episodes, {**kwargs, **(extra or {})}, max_episode_steps=max_episode_steps))
                for v, kwargs in points]
        values = [v for v, _ in points]
        data[name] = [{"value": v if isinstance(v, str) else float(v), "success": r["success"], "laps": r["laps"]}
                      for v, r in zip(values, rows)]
        fig, ax = plt.subplots(figsize=(6, 4))
        x = np.arange(len(values)) if isinstance(values[0], str) else np.array(values, dtype=float)
        ax.plot(x, [100 * r["success"] for r in rows], "o-", color="tab:blue")
        ax.set_ylabel("success [%]", color="tab:blue")
        ax.set_ylim(-5, 105)
        twin = ax.twinx()
        laps = [r["laps"] for r in rows]
        twin.plot(x, laps, "s--", color="tab:orange")
        twin.set_ylim(min(0.0, *laps) * 1.1, max(1.0, *laps) * 1.1)
        twin.set_ylabel("mean laps", color="tab:orange")
        if isinstance(values[0], str):
            ax.set_xticks(x, values)
        ax.set_xlabel(label)
        ax.set_title(f"{brain.name}, {episodes} episodes per point")
        fig.tight_layout()
        fig.savefig(out / f"curve_{name}.png", dpi=100)
        plt.close(fig)
        print(name, " ".join(f"{v if isinstance(v, str) else f'{v:.4g}'}: {100 * d['success']:.0f}%"
                             for v, d in zip(values, data[name])))
    (out / "curves.json").write_text(json.dumps(data, indent=2))
    return data


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    who = parser.add_mutually_exclusive_group(required=True)
    who.add_argument("--policy", type=Path, help="folder of a trained model (SB3: model.zip, vecnormalize.pkl; or an exported policy.npz)")
    who.add_argument("--controller", choices=["classical", "transverse_lqr", "zero", "random"], help="a named controller")
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--out", type=Path, help="where to write results and pictures (default: eval/<agent>)")
    what = parser.add_mutually_exclusive_group()
    what.add_argument("--corners", action="store_true", help="one row per physics corner of the robust-learning goal")
    what.add_argument("--curves", action="store_true", help="robustness curves, one PNG per physical quantity")
    what.add_argument("--commands", action="store_true",
                      help=f"a policy on a commanded pace: each of {COMMAND_SPEEDS} rad/s held, forward and backward "
                           "(commands.json), with the mean speed against the command")
    what.add_argument("--joint-corners", action="store_true",
                      help="the 24 corners of joint_corners(): the hardest quantities at their ends together")
    parser.add_argument("--seed", type=int, default=TEST_SEED,
                        help="with --corners or --joint-corners: episodes seeded SEED + i (default: the test seeds; "
                             f"{VALIDATION_SEED} for choosing between models)")
    parser.add_argument("--robot", action="store_true", help="evaluate under the robot distribution")
    parser.add_argument("--domain-randomization", action="store_true", help="evaluate under the factor ranges")
    parser.add_argument("--observation-noise", type=float, default=0.0, help="observation noise scale")
    parser.add_argument("--latency", type=int, default=0, help="sensing delay [control steps]")
    parser.add_argument("--sensors", action="store_true",
                        help="every table on the sensor observation (observation_mode='sensors'; controllers through the estimator)")
    parser.add_argument("--known-sensors", type=float, nargs="?", const=KNOWN_LATENCY_ERROR, default=None, metavar="ERROR",
                        help="with a controller on --sensors: its estimator told each episode's sensors, the camera's "
                             f"latency ERROR s late (default {KNOWN_LATENCY_ERROR}: the identification's bound on synthetic logs)")
    parser.add_argument("--distribution-sensors", action="store_true",
                        help="with a controller on --sensors: its estimator set for the robot distribution's sensors, "
                             "none told (the camera's latency learned from its geometry, its noise the distribution's RMS)")
    parser.add_argument("--calibrated", metavar="ROBOT",
                        help="every table on a calibrated robot (a preset such as ntnu-2021, or a robot file)")
    parser.add_argument("--gait-log", type=Path, nargs="+", metavar="LOG",
                        help="with a single evaluation: gait_log.png, the gait beside these robot logs' "
                             "(read with the --calibrated robot's camera, default ntnu-2021)")
    args = parser.parse_args(argv)
    if args.gait_log and (args.corners or args.joint_corners or args.curves):
        parser.error("--gait-log goes with a single evaluation")
    extra: dict[str, Any] = {}
    if args.sensors:
        extra["observation_mode"] = "sensors"
    if args.calibrated:
        extra["robot"] = args.calibrated
    kwargs: dict[str, Any] = dict(extra)
    cases = sensor_corners() if args.sensors else None
    if args.calibrated:
        if args.curves or args.joint_corners:
            parser.error("--calibrated goes with a single evaluation or --corners (its own corners)")
        extra.pop("robot")
        cases = calibrated_corners(args.calibrated)
    if args.robot:
        kwargs["domain_randomization"] = "robot"
    elif args.domain_randomization:
        kwargs["domain_randomization"] = True
    if args.observation_noise:
        kwargs["observation_noise"] = args.observation_noise
    if args.latency:
        kwargs["latency"] = args.latency
    if args.known_sensors is not None and (args.policy or not args.sensors):
        parser.error("--known-sensors goes with a controller on --sensors")
    if args.distribution_sensors and (args.policy or not args.sensors or args.known_sensors is not None):
        parser.error("--distribution-sensors goes with a controller on --sensors, without --known-sensors")
    agent = make_agent("ppo" if args.policy else args.controller, args.policy, args.known_sensors, args.distribution_sensors)
    out = args.out or Path("eval") / (args.policy.name if args.policy else args.controller)
    if args.corners:
        corners(agent, args.episodes, out, policy=args.policy, seed=args.seed, extra=extra, cases=cases)
    elif args.joint_corners:
        corners(agent, args.episodes, out, policy=args.policy, cases=joint_corners(), seed=args.seed, name="joint_corners",
                extra=extra)
    elif args.curves:
        curves(agent, args.episodes, out, policy=args.policy, extra=extra)
    elif args.commands:
        rows = corners(agent, args.episodes, out, policy=args.policy, cases=[*command_cases(), SWITCH_CASE], seed=args.seed,
                       name="commands", extra={**extra, **kwargs})
        print("\n" + "\n".join(command_speed_rows(rows[:-1])) + "\n\n" + "\n".join(command_switch_rows(rows[-1])))
    else:
        evaluate(agent, args.episodes, out, policy=args.policy, env_kwargs=kwargs, gait_logs=args.gait_log,
                 log_robot=args.calibrated or "ntnu-2021")


if __name__ == "__main__":
    main()
