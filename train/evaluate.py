"""Evaluate a saved PPO policy or a named controller on ButterflyRoll-v0.

    python train/evaluate.py --policy runs/ppo_default [--episodes 100] [--out DIR] [env options]
    python train/evaluate.py --controller classical|zero|random [--episodes 100] [--out DIR]

Runs seeded episodes on seeds 1_000_000 + i (never used in training), prints one markdown table
row (success rate, laps per episode, mean time per half lap, drop rate, mean and max |u|, fraction
of time slipping), writes ``DIR/results.json``, plots of one episode (``DIR/trajectory.png``:
theta, R_c, varphi, psi against time with contact modes shaded; ``DIR/phase.png``), the
learning curve when the policy folder has one (``DIR/learning_curve.png``) and a GIF of one
episode (``DIR/episode.gif``). Success: at least 3 laps (2 pi each of progress in varphi) within
the episode and no drop.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import butterfly_gym  # noqa: F401  (registers the env)
from butterfly_gym.controllers import RandomTorque, VirtualConstraint, ZeroTorque

SEED_BASE = 1_000_000
COLUMNS = ("success", "laps", "half_lap_s", "drop", "mean_abs_u", "max_abs_u", "slip_fraction")
HEADER = "| agent | episodes | success | laps/episode | half lap [s] | drops | mean abs u [N m] | max abs u [N m] | time slipping |"


class PolicyAgent:
    """A saved PPO model with its observation normalization, acting on encoded observations."""

    def __init__(self, folder: Path) -> None:
        from stable_baselines3 import PPO
        from stable_baselines3.common.vec_env import VecNormalize

        self.model = PPO.load(folder / "model.zip", device="cpu")
        with open(folder / "vecnormalize.pkl", "rb") as f:
            import pickle

            self.norm: VecNormalize = pickle.load(f)

    def act(self, obs: np.ndarray) -> float:
        normalized = self.norm.normalize_obs(obs[None, :])
        action, _ = self.model.predict(normalized, deterministic=True)
        return float(np.asarray(action).reshape(-1)[0])


def run_episode(env: gym.Env, act, seed: int, record: bool = False) -> dict[str, Any]:
    """One episode; returns its statistics (and the trajectory when ``record``)."""
    obs, info = env.reset(seed=seed)
    period = env.unwrapped.config.control_period
    max_torque = env.unwrapped.config.max_torque
    start = info["q"][2]
    sign = 1.0 if env.unwrapped.config.direction == "forward" else -1.0
    crossings, torques, slipping, frames, rows = [], [], 0, [], []
    half_laps_done = 0
    terminated = truncated = False
    steps = 0
    while not (terminated or truncated):
        action = act(obs, info)
        obs, _, terminated, truncated, info = env.step(np.array([action], dtype=np.float32))
        steps += 1
        torques.append(abs(info["torque"]))
        slipping += info["mode"] == "slip"
        progress = sign * (info["q"][2] - start)
        while progress >= (half_laps_done + 1) * np.pi:
            half_laps_done += 1
            crossings.append(steps * period)
        if record:
            rows.append((steps * period, *info["q"], info["mode"]))
            if steps % 4 == 0 and env.render_mode == "rgb_array":
                frames.append(env.render())
    laps = info["laps"]
    intervals = np.diff([0.0, *crossings])
    stats = {
        "success": bool(laps >= 3 and not terminated),
        "laps": float(laps),
        "half_lap_s": float(intervals.mean()) if len(intervals) else float("nan"),
        "drop": bool(terminated),
        "mean_abs_u": float(np.mean(torques)),
        "max_abs_u": float(np.max(torques)),
        "slip_fraction": slipping / steps,
        "max_torque_limit": max_torque,
    }
    if record:
        stats["rows"], stats["frames"] = rows, frames
    return stats


def summarize(name: str, episodes: list[dict[str, Any]]) -> dict[str, Any]:
    """Aggregates episode statistics into one row."""
    half = [e["half_lap_s"] for e in episodes if np.isfinite(e["half_lap_s"])]
    return {
        "agent": name,
        "episodes": len(episodes),
        "success": float(np.mean([e["success"] for e in episodes])),
        "laps": float(np.mean([e["laps"] for e in episodes])),
        "half_lap_s": float(np.mean(half)) if half else float("nan"),
        "drop": float(np.mean([e["drop"] for e in episodes])),
        "mean_abs_u": float(np.mean([e["mean_abs_u"] for e in episodes])),
        "max_abs_u": float(np.max([e["max_abs_u"] for e in episodes])),
        "slip_fraction": float(np.mean([e["slip_fraction"] for e in episodes])),
    }


def table_row(row: dict[str, Any]) -> str:
    """The summary as a markdown table row."""
    return (f"| {row['agent']} | {row['episodes']} | {100 * row['success']:.0f}% | {row['laps']:.2f} | {row['half_lap_s']:.2f} | "
            f"{100 * row['drop']:.0f}% | {row['mean_abs_u']:.4f} | {row['max_abs_u']:.4f} | {100 * row['slip_fraction']:.1f}% |")


def plots(episode: dict[str, Any], out: Path, policy: Path | None) -> None:
    """Trajectory, phase portrait and learning curve (PNG), GIF of the episode."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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
    dvarphi = np.gradient(q[:, 2], t)
    ax.plot(np.mod(q[:, 2], 2 * np.pi), dvarphi, ".", ms=1)
    ax.set_xlabel("varphi mod 2 pi [rad]")
    ax.set_ylabel("varphi' [rad/s]")
    fig.tight_layout()
    fig.savefig(out / "phase.png", dpi=100)
    plt.close(fig)
    curve = None if policy is None else policy / "eval" / "evaluations.npz"
    if curve is not None and curve.exists():
        data = np.load(curve)
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(data["timesteps"], data["results"].mean(axis=1))
        ax.set_xlabel("training env steps")
        ax.set_ylabel("mean evaluation return")
        fig.tight_layout()
        fig.savefig(out / "learning_curve.png", dpi=100)
        plt.close(fig)
    if episode["frames"]:
        from PIL import Image

        images = [Image.fromarray(f).resize((240, 240)) for f in episode["frames"]]
        images[0].save(out / "episode.gif", save_all=True, append_images=images[1:], duration=40, loop=0)


def evaluate(agent: str, episodes: int, out: Path, policy: Path | None = None, env_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """Runs the episodes, prints the table row, writes results and pictures into ``out``."""
    kwargs = dict(env_kwargs or {})
    out.mkdir(parents=True, exist_ok=True)
    if agent == "ppo":
        if policy is None:
            raise ValueError("--policy FOLDER is needed for a PPO evaluation")
        brain = PolicyAgent(policy)
        act = lambda obs, info: brain.act(obs)  # noqa: E731
        env = gym.make("ButterflyRoll-v0", render_mode="rgb_array", **kwargs)
    else:
        controller = {"classical": VirtualConstraint, "zero": ZeroTorque, "random": RandomTorque}[agent]()
        act = lambda obs, info: controller(info["q"], info["qd"])  # noqa: E731
        env = gym.make("ButterflyRoll-v0", render_mode="rgb_array", **kwargs)
    results = []
    for i in range(episodes):
        if agent != "ppo":
            controller.reset(SEED_BASE + i)
        results.append(run_episode(env, act, SEED_BASE + i, record=i == 0))
    first = results[0]
    plots(first, out, policy)
    row = summarize(agent if agent != "ppo" else f"ppo ({policy.name})", results)
    row["env_kwargs"] = kwargs
    print(HEADER)
    print("|---" * 9 + "|")
    print(table_row(row))
    for e in results:
        e.pop("rows", None)
        e.pop("frames", None)
    (out / "results.json").write_text(json.dumps({"summary": row, "episodes": results}, indent=2))
    return row


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    who = parser.add_mutually_exclusive_group(required=True)
    who.add_argument("--policy", type=Path, help="folder of a trained model (model.zip, vecnormalize.pkl)")
    who.add_argument("--controller", choices=["classical", "zero", "random"], help="a named controller")
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--out", type=Path, help="where to write results and pictures (default: eval/<agent>)")
    parser.add_argument("--domain-randomization", action="store_true", help="evaluate under the default randomization")
    parser.add_argument("--observation-noise", type=float, default=0.0, help="observation noise scale")
    args = parser.parse_args(argv)
    kwargs: dict[str, Any] = {}
    if args.domain_randomization:
        kwargs["domain_randomization"] = True
    if args.observation_noise:
        kwargs["observation_noise"] = args.observation_noise
    agent = "ppo" if args.policy else args.controller
    out = args.out or Path("eval") / (args.policy.name if args.policy else args.controller)
    evaluate(agent, args.episodes, out, policy=args.policy, env_kwargs=kwargs)


if __name__ == "__main__":
    main()
