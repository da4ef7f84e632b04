"""Command line of :mod:`bench`: run the sections, print the tables, write JSON."""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from typing import Any

import numpy as np

from bench import envs
from bench.train import TRAINERS

SECTIONS = ("step", "single", "vector", "physics", "ppo", "clients", "trainers", "train")
#: Sections that run only when named (they train policies: minutes per seed).
NAMED_ONLY = ("trainers", "train")


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()}"


def step_section() -> tuple[dict[str, Any], list[str]]:
    from bench import step

    r = step.table()
    lines = ["| regime (10 ms control step, robot plate, defaults) | us per step |", "|---|---|"]
    lines += [f"| {name} | {us:.2f} |" for name, us in r.items()]
    return r, lines


def single_section(seconds: float) -> tuple[dict[str, Any], list[str]]:
    rates = envs.single_table(seconds)
    ours = rates["ButterflyRoll-v0"]
    lines = ["| env (gym.make, random actions) | steps/s | ButterflyRoll-v0 / env |", "|---|---|---|"]
    lines += [f"| {name} | {rate:,.0f} | {ours / rate:.2f}x |" for name, rate in rates.items()]
    return rates, lines


def vector_section(seconds: float) -> tuple[dict[str, Any], list[str]]:
    rates = envs.vector_table(seconds)
    threads = os.cpu_count() or 1
    lines = [
        f"| N | ButterflyRoll-v0 make_vec, {threads} threads | per thread | make_vec, 1 thread | CartPole-v1 numpy vector env "
        "(1 thread) | SyncVectorEnv over ButterflyRoll-v0 (1 thread) | ours, 1 thread / SyncVectorEnv |",
        "|---|---|---|---|---|---|---|",
    ]
    for n in envs.SIZES:
        ours, one = rates[f"ButterflyRoll-v0 make_vec N={n}"], rates[f"ButterflyRoll-v0 make_vec N={n} (1 thread)"]
        cart, sync = rates[f"CartPole-v1 make_vec N={n} (numpy)"], rates[f"ButterflyRoll-v0 SyncVectorEnv N={n}"]
        lines.append(f"| {n} | {ours:,.0f} | {ours / threads:,.0f} | {one:,.0f} | {cart:,.0f} | {sync:,.0f} | {one / sync:.1f}x |")
    return rates, lines


def physics_section() -> tuple[dict[str, Any], list[str]]:
    from bench import physics
    from butterfly_gym.mujoco_peer import BUILDS

    r = physics.table()
    c, roll, rest, hit = r["circle"], r["rolling"], r["rest"], r["impact"]
    free, slip = c["frictionless"], c["friction 1"]

    def row(scenario: str, quantity: str, ours: str, per_build) -> str:
        return f"| {scenario} | {quantity} | {ours} | " + " | ".join(per_build(b.label) for b in BUILDS) + " |"

    def sci(x: float) -> str:
        return f"{x:.1e}"

    def speeds(scenario: str, s: dict[str, float]) -> str:
        return row(scenario, "simulated s per wall s (10 ms calls)", f"{s['ours']:,.0f}",
                   lambda b: f"{s[b]:,.0f} (ours {s['ours'] / s[b]:.0f}x)")

    def error(angle: float) -> str:
        return f"{angle - c['analytic, frictionless']:+.1e}"

    lines = ["| scenario | quantity (reference) | ours | " + " | ".join(b.label for b in BUILDS) + " |",
             "|---|---|---|" + "---|" * len(BUILDS)]
    lines += [
        row("circle, frictionless", f"separation angle error [rad] (analytic {c['analytic, frictionless']:.6f})",
            error(free["ours"]["angle"]), lambda b: error(free["mujoco"][b]["angle"])),
        row("circle, frictionless", "contact losses up to separation (1)", f"{free['ours']['contact_losses']}",
            lambda b: f"{free['mujoco'][b]['contact_losses']}"),
        row("circle, friction 1", "contact losses up to separation (1)", f"{slip['ours']['contact_losses']}",
            lambda b: f"{slip['mujoco'][b]['contact_losses']}"),
        row("rolling 10 s", "energy drift / oscillation energy (0)", sci(roll["ours"]["energy_drift"]),
            lambda b: f"{roll['mujoco'][b]['energy_drift']:.2f}"),
        row("rolling 10 s", "deepest penetration [m] (0)", sci(roll["ours"]["penetration"]),
            lambda b: sci(roll["mujoco"][b]["penetration"])),
        row("rolling 10 s", "contact losses (0)", f"{roll['ours']['contact_losses']}", lambda b: f"{roll['mujoco'][b]['contact_losses']}"),
        row("rest 10 s", "creep of the ball centre [m] (0)", sci(rest["ours"]["creep"]), lambda b: sci(rest["mujoco"][b]["creep"])),
        row("rest 10 s", "penetration [m] (0)", sci(rest["ours"]["penetration"]), lambda b: sci(rest["mujoco"][b]["penetration"])),
        row("impact 2 s", "deepest penetration [m] (0; ours at the 10 ms samples)", sci(hit["ours"]["penetration"]),
            lambda b: sci(hit["mujoco"][b]["penetration"])),
        speeds("rolling 10 s", roll["speed"]),
        speeds("impact 2 s", hit["speed"]),
    ]
    return r, lines


def rate_table(rates: dict[str, float], base: str, columns: tuple[str, str, str]) -> list[str]:
    """Markdown rows of ``rates`` (steps per second) with each one's ratio to ``rates[base]``,
    under the three column titles ``columns``."""
    lines = ["| " + " | ".join(columns) + " |", "|---|---|---|"]
    return lines + [f"| {name} | {rate:,.0f} | {rate / rates[base]:.2f} |" for name, rate in rates.items()]


def ppo_section() -> tuple[dict[str, Any], list[str]]:
    from bench import ppo

    r = ppo.table()
    return r, rate_table(r, "zero-cost VecEnv", ("env (16 envs, default PPO config)", "PPO steps/s", "/ zero-cost"))


def clients_section(seconds: float) -> tuple[dict[str, Any], list[str]]:
    from bench import clients

    rates = clients.table(seconds)
    return rates, rate_table(rates, "Gymnasium make_vec (native batch)",
                             (f"env interface ({clients.NUM_ENVS} envs, zero actions)", "steps/s", "/ native make_vec"))


def trainers_section() -> tuple[dict[str, Any], list[str]]:
    from bench import trainers

    rates = trainers.table()
    return rates, rate_table(rates, trainers.BASELINE,
                             ("PPO library on the native batch", "env steps/s, training end to end", "/ SB3 baseline"))


def train_section(seeds: int, trainers: list[str], output: str | None) -> tuple[dict[str, Any], list[str]]:
    from bench import train

    r = train.table(seeds, trainers, output)
    lines = ["| trainer | seed | time to target [s] | steps to target | env steps/s | / native batch, 1 thread | "
             "physics | env | inference | update | other |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, result in r.items():
        native = result["native_steps_per_second"]
        for x in result["runs"]:
            split = x["split_seconds"]
            shares = " | ".join(f"{split[part] / x['trained_seconds']:.0%}" for part in ("physics", "env", "inference", "update", "other"))
            reached = "-" if x["seconds"] is None else f"{x['seconds']:.0f}"
            steps = "not reached" if x["steps"] is None else f"{x['steps']:,}"
            lines.append(f"| {label} | {x['seed']} | {reached} | {steps} | {x['steps_per_second']:,.0f} | "
                         f"{x['steps_per_second'] / native:.1%} | {shares} |")
    return r, lines


def goals(results: dict[str, Any]) -> list[str]:
    """The speed goals that compare with peers in the same run, each with the ratio measured and
    whether it is met (absolute speeds differ between machines by up to 4x: they are reported in
    the tables, not judged), and the training goals of the fast path."""
    checks: list[tuple[str, float, bool]] = []

    def ratio(name: str, value: float, target: float) -> None:
        checks.append((name, value, value >= target))

    single = results.get("single", {})
    if "CartPole-v1" in single:
        ratio("single env >= CartPole-v1", single["ButterflyRoll-v0"] / single["CartPole-v1"], 1.0)
    if "InvertedPendulum-v5" in single:
        ratio("single env >= 5x InvertedPendulum-v5", single["ButterflyRoll-v0"] / single["InvertedPendulum-v5"], 5.0)
    if "physics" in results:
        speed = results["physics"]["rolling"]["speed"]
        ratio("physics >= 20x MuJoCo 1 ms (rolling)", speed["ours"] / speed["MuJoCo 1 ms"], 20.0)
    if "ppo" in results:
        r = results["ppo"]
        ratio("PPO within 5% of zero-cost", r["ButterflyVecEnv"] / r["zero-cost VecEnv"], 0.95)
    for label, result in results.get("train", {}).items():
        times = [x["seconds"] if x["seconds"] is not None else float("inf") for x in result["runs"]]
        checks.append((f"{label}: median time to target <= 120 s", float(np.median(times)), float(np.median(times)) <= 120.0))
        checks.append((f"{label}: every seed's time to target <= 240 s", max(times), max(times) <= 240.0))
        rate = min(x["steps_per_second"] for x in result["runs"])
        ratio(f"{label}: slowest seed's training >= 1e5 env steps/s", rate / 1e5, 1.0)
        ratio(f"{label}: slowest seed's training >= 25% of the native batch on 1 thread", rate / result["native_steps_per_second"], 0.25)
    if not checks:
        return []
    lines = ["| goal | measured | met |", "|---|---|---|"]
    lines += [f"| {name} | {value:.2f} | {'yes' if met else 'no'} |" for name, value, met in checks]
    return lines


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(prog="python -m bench", description=__doc__)
    parser.add_argument("--seconds", type=float, default=2.0, help="time per env-speed case [s] (default 2)")
    parser.add_argument("--sections", default=",".join(x for x in SECTIONS if x not in NAMED_ONLY),
                        help=f"comma-separated subset of {','.join(SECTIONS)} (default: all but {','.join(NAMED_ONLY)})")
    parser.add_argument("--train-seeds", type=int, default=5, help="seeds per trainer in the train section (default 5)")
    parser.add_argument("--trainers", default="sb3,sbx", help="trainers of the train section (default sb3,sbx)")
    parser.add_argument("--train-output", help="keep the train section's runs in this folder (TRAINER/seed_S)")
    parser.add_argument("--json", default="bench.json", help="where to write the results (default bench.json)")
    args = parser.parse_args(argv)
    sections = [s.strip() for s in args.sections.split(",") if s.strip()]
    unknown = set(sections) - set(SECTIONS)
    if unknown:
        parser.error(f"unknown sections {sorted(unknown)}; choose from {', '.join(SECTIONS)}")
    trainers = [t.strip() for t in args.trainers.split(",") if t.strip()]
    if set(trainers) - set(TRAINERS):
        parser.error(f"unknown trainers {sorted(set(trainers) - set(TRAINERS))}; choose from {', '.join(TRAINERS)}")
    if "physics" in sections and not envs.mujoco_available():
        print("physics: skipped (MuJoCo not installed: pip install -e '.[bench]')")
        sections.remove("physics")
    start = time.perf_counter()
    results: dict[str, Any] = {"machine": machine()}
    print(f"machine: {results['machine']}\n")
    runners = {
        "step": step_section,
        "single": lambda: single_section(args.seconds),
        "vector": lambda: vector_section(args.seconds),
        "physics": physics_section,
        "ppo": ppo_section,
        "clients": lambda: clients_section(args.seconds),
        "trainers": trainers_section,
        "train": lambda: train_section(args.train_seeds, trainers, args.train_output),
    }
    for name in sections:
        results[name], lines = runners[name]()
        print("\n".join(lines) + "\n")
    print("\n".join(goals(results)))
    results["seconds"] = time.perf_counter() - start
    print(f"\n{results['seconds']:.0f} s in all")
    with open(args.json, "w") as f:
        json.dump(results, f, indent=2)
    return results


if __name__ == "__main__":
    main()
