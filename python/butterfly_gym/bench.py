"""Steps per second of ``ButterflyRoll-v0`` against peers in the same run.

Run ``python -m butterfly_gym.bench [--seconds S] [--json FILE]``: prints a markdown table with
ratios and writes the numbers as JSON. Each case runs zero actions for about ``S`` seconds.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import butterfly_gym  # noqa: F401  (registers the env)


def _rate(step: Callable[[], int], seconds: float) -> float:
    """Env steps per second of repeated calls of ``step`` (which returns the steps it took)."""
    step()
    done, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        done += step()
    return done / (time.perf_counter() - start)


def single(env_id: str, seconds: float) -> float:
    """Steps per second of one env made with ``gym.make``, resetting when an episode ends."""
    env = gym.make(env_id)
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype) if env.action_space.shape else 0

    def run() -> int:
        for _ in range(100):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return 100

    return _rate(run, seconds)


def vector(num_envs: int, seconds: float) -> float:
    """Env steps per second of ``gym.make_vec("ButterflyRoll-v0", num_envs)``."""
    env = gym.make_vec("ButterflyRoll-v0", num_envs=num_envs)
    env.reset(seed=0)
    actions = np.zeros((num_envs, 1), dtype=np.float32)

    def run() -> int:
        for _ in range(10):
            env.step(actions)
        return 10 * num_envs

    return _rate(run, seconds)


def main(argv: list[str] | None = None) -> dict[str, float]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=3.0, help="time per case [s] (default 3)")
    parser.add_argument("--json", default="bench.json", help="where to write the results (default bench.json)")
    args = parser.parse_args(argv)
    results = {
        "ButterflyRoll-v0 (gym.make)": single("ButterflyRoll-v0", args.seconds),
        "CartPole-v1 (gym.make)": single("CartPole-v1", args.seconds),
        "ButterflyRoll-v0 make_vec N=16": vector(16, args.seconds),
        "ButterflyRoll-v0 make_vec N=256": vector(256, args.seconds),
    }
    cartpole = results["CartPole-v1 (gym.make)"]
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print("| case | env steps/s | vs CartPole-v1 single |\n|---|---|---|")
    for name, rate in results.items():
        print(f"| {name} | {rate:,.0f} | {rate / cartpole:.2f}x |")
    with open(args.json, "w") as f:
        json.dump(results, f, indent=2)
    return results


if __name__ == "__main__":
    main()
