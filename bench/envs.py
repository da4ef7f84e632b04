"""Env steps per second: single envs through ``gymnasium.make`` and vector envs, ours and peers.

Every case steps pre-drawn uniform random actions (seeded) for about ``seconds`` of wall time and
resets whatever ends (single envs by hand, vector envs by their autoreset), so episode ends cost
what they cost in training.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import gymnasium as gym

import butterfly_gym  # noqa: F401  (registers the env)

#: Single-env peers: Gymnasium's CartPole (Euler in Python), Pendulum, MuJoCo's InvertedPendulum.
SINGLE = ("ButterflyRoll-v0", "CartPole-v1", "Pendulum-v1", "InvertedPendulum-v5")
#: Batch sizes of the vector-env cases.
SIZES = (16, 256, 1024)


def rate(step: Callable[[], int], seconds: float) -> float:
    """Env steps per second of repeated calls of ``step`` (which returns the env steps it took)."""
    step()
    done, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        done += step()
    return done / (time.perf_counter() - start)


def _actions(space: gym.Space, count: int) -> list:
    """``count`` actions drawn from ``space`` (batched for a vector env), seeded."""
    space.seed(0)
    return [space.sample() for _ in range(count)]


def _stepping(env: gym.Env | gym.vector.VectorEnv, actions: list, steps: int, manual_reset: bool) -> Callable[[], int]:
    """A function that steps ``env`` 10 times through ``actions`` and returns ``steps`` per call
    (1 for a single env, the batch size for a vector env), resetting by hand if asked."""
    cursor = 0

    def run() -> int:
        nonlocal cursor
        for _ in range(10):
            _, _, terminated, truncated, _ = env.step(actions[cursor])
            cursor = (cursor + 1) % len(actions)
            if manual_reset and (terminated or truncated):
                env.reset()
        return 10 * steps

    return run


def single(env_id: str, seconds: float) -> float:
    """Steps per second of one env made with ``gym.make``, reset by hand when an episode ends."""
    env = gym.make(env_id)
    env.reset(seed=0)
    result = rate(_stepping(env, _actions(env.action_space, 1000), 1, manual_reset=True), seconds)
    env.close()
    return result


def vector(env_id: str, num_envs: int, seconds: float, mode: str = "vector_entry_point", **kwargs) -> float:
    """Env steps per second of ``gym.make_vec(env_id, num_envs, vectorization_mode=mode, **kwargs)``."""
    env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode, **kwargs)
    env.reset(seed=0)
    result = rate(_stepping(env, _actions(env.action_space, 100), num_envs, manual_reset=False), seconds)
    env.close()
    return result


def mujoco_available() -> bool:
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return False
    return True


def single_table(seconds: float) -> dict[str, float]:
    """Steps per second of each single-env case (MuJoCo's peer only where mujoco is installed)."""
    ids = [i for i in SINGLE if i != "InvertedPendulum-v5" or mujoco_available()]
    return {env_id: single(env_id, seconds) for env_id in ids}


def vector_table(seconds: float, sizes: tuple[int, ...] = SIZES) -> dict[str, float]:
    """Env steps per second of our native vector env (one thread per core, and one thread),
    Gymnasium's numpy CartPole vector env and SyncVectorEnv over our single env (both one
    thread), at each size."""
    results = {}
    for n in sizes:
        results[f"ButterflyRoll-v0 make_vec N={n}"] = vector("ButterflyRoll-v0", n, seconds)
        results[f"ButterflyRoll-v0 make_vec N={n} (1 thread)"] = vector("ButterflyRoll-v0", n, seconds, num_threads=1)
        results[f"CartPole-v1 make_vec N={n} (numpy)"] = vector("CartPole-v1", n, seconds)
        results[f"ButterflyRoll-v0 SyncVectorEnv N={n}"] = vector("ButterflyRoll-v0", n, seconds, "sync")
    return results
