"""Train PPO with RLlib (Ray's new API stack) on ButterflyRoll-v0, evaluate it on unseen seeds
and export the policy for ``train/evaluate.py --policy``.

    python train/rllib_ppo.py [--config train/configs/rllib_ppo.yaml] [--iterations N]
                              [--env-runners K] [--envs-per-runner M] [--address ADDR] [--output DIR]
    python train/rllib_ppo.py --throughput     # env runners sampling against the native batch alone
    python train/rllib_ppo.py --profile        # where one env runner's sampling time goes

Without ``--address`` Ray starts embedded on this machine; ``--address auto`` (or
``ray://host:10001``) joins a running cluster. Each env runner steps one native batch of
``envs_per_runner`` episodes through the env's ``vector_entry_point`` (RLlib's
``gym_env_vectorize_mode="vector_entry_point"``), so the batch, not Gymnasium's sub-env loop, is
what RLlib samples. The output folder gets RLlib checkpoints (``checkpoint_*``, each with its
exported deterministic actor, ``policy.npz``: its layers as arrays, encoded observation in,
action out), the one with the best success on validation episodes (seeds 2,000,000 + i) as
``policy.npz``, ``config.yaml``, ``results.json`` (test episodes, seeds 1,000,000 + i) and
``summary.json``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import yaml

from butterfly_gym import policies

DEFAULT_CONFIG = Path(__file__).resolve().parent / "configs" / "rllib_ppo.yaml"


def algorithm_config(config: dict[str, Any]):
    """The RLlib ``PPOConfig`` of a YAML config."""
    import gymnasium as gym
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    ppo = dict(config["ppo"])
    model = ppo.pop("model", {})
    return (
        PPOConfig()
        .environment("butterfly_gym:ButterflyRoll-v0", env_config=dict(config["env"].get("kwargs", {})))
        .env_runners(num_env_runners=int(config["env_runners"]), num_envs_per_env_runner=int(config["envs_per_runner"]),
                     gym_env_vectorize_mode=gym.VectorizeMode.VECTOR_ENTRY_POINT)
        .training(**ppo)
        .rl_module(model_config=DefaultModelConfig(**model))
        .debugging(seed=int(config["seed"]))
    )


def export_policy(module, path: Path) -> None:
    """The module's deterministic actor (its encoder, then its policy head; the action is the
    mean of the Gaussian) as ``policy.npz`` (:mod:`butterfly_gym.policies`), which needs neither
    Ray nor torch to run."""
    policies.save(path, policies.torch_layers([module.encoder, module.pi]))


def select(output: Path, episodes: int, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The exported checkpoint with the best success on validation episodes (seeds 2,000,000
    + i, ties to the later one), copied to ``output/policy.npz``; the scores."""
    import shutil

    from evaluation import VALIDATION_SEED, PolicyAgent, run_episodes, summarize

    folders = sorted(output.glob("checkpoint_[0-9]*")) + [output / "checkpoint_final"]
    scores = [summarize("", run_episodes(PolicyAgent(f), episodes, env_kwargs, seed=VALIDATION_SEED))["success"] for f in folders]
    best = max(range(len(folders)), key=lambda i: (scores[i], i))
    shutil.copy(folders[best] / "policy.npz", output / "policy.npz")
    return {"checkpoint": folders[best].name, "validation_success": {f.name: s for f, s in zip(folders, scores)}}


def train(config: dict[str, Any], output: Path, address: str | None = None) -> dict[str, Any]:
    """Trains as the config says, saves checkpoints and the exported policy under ``output``."""
    import ray

    output.mkdir(parents=True, exist_ok=True)
    (output / "config.yaml").write_text(yaml.safe_dump(config))
    ray.init(address=address, include_dashboard=False, log_to_driver=False, ignore_reinit_error=True)
    algo = algorithm_config(config).build_algo()
    start, history = time.perf_counter(), []
    try:
        for i in range(int(config["iterations"])):
            result = algo.train()
            runners = result.get("env_runners", {})
            history.append({"iteration": i + 1, "env_steps": int(runners.get("num_env_steps_sampled_lifetime", 0)),
                            "episode_return_mean": runners.get("episode_return_mean"), "seconds": time.perf_counter() - start})
            print(json.dumps(history[-1]), flush=True)
            if (i + 1) % int(config["checkpoint_every"]) == 0:
                folder = output / f"checkpoint_{i + 1:05d}"
                algo.save(str(folder.resolve()))
                export_policy(algo.get_module(), folder / "policy.npz")
        final = output / "checkpoint_final"
        algo.save(str(final.resolve()))
        export_policy(algo.get_module(), final / "policy.npz")
    finally:
        algo.stop()
        ray.shutdown()
    choice = select(output, int(config["eval"].get("validation_episodes", 50)), dict(config["env"].get("kwargs", {})))
    summary = {"iterations": len(history), "env_steps": history[-1]["env_steps"] if history else 0,
               "seconds": time.perf_counter() - start, "selected": choice, "history": history}
    (output / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def throughput(config: dict[str, Any], address: str | None = None, steps_per_runner: int = 20_000) -> dict[str, float]:
    """Env steps per second of RLlib's env runners sampling (policy inference included, no
    training), against the same native batches stepped alone under uniform random actions, one
    per runner, in this process one after the other (so the per-runner rates compare)."""
    import gymnasium as gym
    import numpy as np
    import ray

    ray.init(address=address, include_dashboard=False, log_to_driver=False, ignore_reinit_error=True)
    algo = algorithm_config(config).build_algo()
    try:
        group = algo.env_runner_group

        def sample(n):
            return group.foreach_env_runner(lambda r: sum(len(e) for e in r.sample(num_timesteps=n)), local_env_runner=False)

        sample(1000)
        start = time.perf_counter()
        sampled = sum(sample(steps_per_runner))
        rllib = sampled / (time.perf_counter() - start)
    finally:
        algo.stop()
        ray.shutdown()
    runners, envs = int(config["env_runners"]), int(config["envs_per_runner"])
    env = gym.make_vec("butterfly_gym:ButterflyRoll-v0", num_envs=envs, vectorization_mode="vector_entry_point",
                       **config["env"].get("kwargs", {}))
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (steps_per_runner // envs, envs, 1))
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    native = actions.shape[0] * envs / (time.perf_counter() - start)
    env.close()
    return {"rllib_env_steps_per_s": rllib, "rllib_per_runner": rllib / runners, "native_batch_env_steps_per_s": native,
            "per_runner_over_native": rllib / runners / native}


def sampling_profile(config: dict[str, Any], steps: int = 20_000) -> dict[str, Any]:
    """Where an env runner's sampling time goes: one env runner in this process (the config's
    envs per runner, no remote runners) samples ``steps`` env steps under cProfile, after a
    warm-up; the time under each call its sampling loop (``_sample``) makes, as shares of the
    loop's, the native batch's own step (``Batch.step``, Rust) among them, and the sampling rate
    with and without the profiler."""
    import cProfile
    import pstats

    import ray

    ray.init(include_dashboard=False, log_to_driver=False, ignore_reinit_error=True)
    algo = algorithm_config({**config, "env_runners": 0}).build_algo()
    try:
        runner = algo.env_runner
        runner.sample(num_timesteps=1000)
        start = time.perf_counter()
        plain = sum(len(e) for e in runner.sample(num_timesteps=steps)) / (time.perf_counter() - start)
        profiler = cProfile.Profile()
        profiler.enable()
        sampled = sum(len(e) for e in runner.sample(num_timesteps=steps))
        profiler.disable()
    finally:
        algo.stop()
        ray.shutdown()
    stats = pstats.Stats(profiler).stats
    loop = max((f for f in stats if f[2] == "_sample"), key=lambda f: stats[f][3])
    total = stats[loop][3]
    calls = {f"{Path(f[0]).name}:{f[2]}": v[4][loop][3] / total for f, v in stats.items() if loop in v[4]}
    calls["(the loop's own lines)"] = stats[loop][2] / total
    physics = sum(v[3] for f, v in stats.items() if "step" in f[2] and "butterfly_gym._native.Batch" in f[2]) / total
    return {"env_steps": sampled, "steps_per_s": plain, "steps_per_s_profiled": sampled / total,
            "native_batch_step_share": physics, "calls": dict(sorted(calls.items(), key=lambda kv: -kv[1]))}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", type=Path, default=DEFAULT_CONFIG)
    parser.add_argument("--iterations", type=int, help="override the config's iterations")
    parser.add_argument("--env-runners", type=int, help="override the config's env_runners")
    parser.add_argument("--envs-per-runner", type=int, help="override the config's envs_per_runner")
    parser.add_argument("--address", help="a Ray cluster to join (default: Ray embedded on this machine)")
    parser.add_argument("--output", type=Path, help="override the config's output folder")
    parser.add_argument("--episodes", type=int, help="test episodes (default: the config's eval.episodes)")
    parser.add_argument("--throughput", action="store_true", help="measure sampling against the native batch alone, no training")
    parser.add_argument("--profile", action="store_true", help="where one env runner's sampling time goes (cProfile), no training")
    args = parser.parse_args(argv)
    config = yaml.safe_load(args.config.read_text())
    for key, value in (("iterations", args.iterations), ("env_runners", args.env_runners), ("envs_per_runner", args.envs_per_runner)):
        if value is not None:
            config[key] = value
    if args.throughput:
        print(json.dumps(throughput(config, args.address)))
        return
    if args.profile:
        print(json.dumps(sampling_profile(config)))
        return
    output = args.output or Path(config["output"])
    train(config, output, args.address)

    from evaluation import PolicyAgent, run_episodes, summarize

    episodes = args.episodes or int(config["eval"]["episodes"])
    results = summarize("rllib ppo", run_episodes(PolicyAgent(output), episodes, dict(config["env"].get("kwargs", {}))))
    (output / "results.json").write_text(json.dumps(results, indent=2))
    print(json.dumps(results))


if __name__ == "__main__":
    main()
