"""Train K seeds of a PPO config in parallel processes, choose each seed's checkpoint on
validation episodes, test it, and write one table across seeds.

    python train/sweep.py [--config train/configs/ppo_default.yaml] [--seeds 5] [--workers 2]
                          [--total-timesteps N] [--output runs/sweep] [--episodes 100]
                          [--backend local|ray] [--address ADDR]

For each seed ``s`` (0 .. K-1, or ``--first-seed``), ``train/ppo.py``'s training runs in its own
process (one torch thread) into ``OUTPUT/seed_s``. Every saved checkpoint and the final model are
then scored on validation episodes (seeds 2_000_000 + i) on each of :data:`DISTRIBUTIONS`: the
default env, the robot distribution and its stress end (``evaluation.STRESS``: a 2-step delay and
low friction); the best (highest mean of the success rates, ties to the later checkpoint) is
copied to ``OUTPUT/seed_s/selected``. Only then is it tested, on test episodes (seeds
1_000_000 + i) on the same. The table (``OUTPUT/sweep.md``, ``OUTPUT/sweep.json``) gives per-seed
test success and, across seeds, the interquartile mean (IQM) with a 95% percentile-bootstrap
interval (scipy; rliable's bootstrap needs the ``arch`` package, which does not import with
pandas 3).

``--backend ray`` runs each seed (training, selection and test) as a Ray Tune trial of one CPU,
at most ``--workers`` at once, on Ray embedded here or on the cluster at ``--address``; the
table is the same. Tune's own records go to ``OUTPUT/tune``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import shutil
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import torch
from scipy import stats

import ppo
from evaluation import STRESS, TEST_SEED, VALIDATION_SEED, PolicyAgent, run_episodes, summarize

#: What a sweep validates and tests on: name, label in the table, env arguments.
DISTRIBUTIONS = [("nominal", "default env", {}), ("robot", "robot distribution", {"domain_randomization": "robot"}),
                 ("stress", "stress", STRESS)]


def train_seed(config: dict[str, Any], seed: int, output: Path) -> Path:
    """One training run (in a worker process)."""
    config = dict(config, seed=seed, torch_threads=1)
    folder = output / f"seed_{seed}"
    ppo.train(config, folder, progress_bar=False)
    return folder


def candidates(folder: Path) -> list[Path]:
    """The run's checkpoints as policy folders (model.zip, vecnormalize.pkl, config.yaml), in
    training order, then the final model."""
    found = []
    for zip_file in sorted((folder / "checkpoints").glob("ppo_*_steps.zip"), key=lambda p: int(p.stem.split("_")[1])):
        steps = zip_file.stem.split("_")[1]
        norm = folder / "checkpoints" / f"ppo_vecnormalize_{steps}_steps.pkl"
        if not norm.exists():
            continue
        target = folder / "candidates" / steps
        target.mkdir(parents=True, exist_ok=True)
        shutil.copy(zip_file, target / "model.zip")
        shutil.copy(norm, target / "vecnormalize.pkl")
        shutil.copy(folder / "config.yaml", target / "config.yaml")
        found.append(target)
    return [*found, folder]


def success(agent: PolicyAgent, episodes: int, kwargs: dict[str, Any], seed: int) -> float:
    return summarize("", run_episodes(agent, episodes, kwargs, seed=seed))["success"]


def select(folder: Path, episodes: int) -> tuple[Path, list[dict[str, Any]]]:
    """The candidate with the best validation score, copied to ``folder/selected``."""
    scores = []
    for candidate in candidates(folder):
        agent = PolicyAgent(candidate)
        rates = {name: success(agent, episodes, kwargs, VALIDATION_SEED) for name, _, kwargs in DISTRIBUTIONS}
        scores.append({"candidate": str(candidate), **rates, "score": sum(rates.values()) / len(rates)})
    best = max(range(len(scores)), key=lambda i: (scores[i]["score"], i))
    chosen = Path(scores[best]["candidate"])
    selected = folder / "selected"
    selected.mkdir(exist_ok=True)
    # policy.npz: the export PolicyAgent wrote of the chosen candidate
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "policy.npz"):
        shutil.copy(chosen / name, selected / name)
    if (folder / "eval").exists():
        shutil.copytree(folder / "eval", selected / "eval", dirs_exist_ok=True)
    return selected, scores


def test_seed(folder: Path, validation_episodes: int, episodes: int) -> dict[str, Any]:
    """Selection on validation seeds, then the test (in a worker process)."""
    torch.set_num_threads(1)
    selected, scores = select(folder, validation_episodes)
    agent = PolicyAgent(selected)
    tests = {name: summarize(name, run_episodes(agent, episodes, kwargs, seed=TEST_SEED)) for name, _, kwargs in DISTRIBUTIONS}
    return {"folder": str(folder), "validation": scores, **tests}


def seed_trial(config: dict[str, Any], output: Path, validation_episodes: int, episodes: int, seed: int) -> dict[str, Any]:
    """One seed of a sweep, from training to test, with its result saved as ``trial.json``."""
    result = test_seed(train_seed(config, seed, output), validation_episodes, episodes)
    (output / f"seed_{seed}" / "trial.json").write_text(json.dumps(result, indent=2))
    return result


def run_on_ray(config: dict[str, Any], seeds: list[int], output: Path, validation_episodes: int, episodes: int, workers: int,
               address: str | None) -> list[dict[str, Any]]:
    """The seeds as Ray Tune trials (one CPU each, ``workers`` at once); their results."""
    import os

    import ray
    from ray import tune

    here = str(Path(__file__).resolve().parent)
    path = os.pathsep.join(p for p in (here, os.environ.get("PYTHONPATH", "")) if p)
    ray.init(address=address, include_dashboard=False, log_to_driver=False, ignore_reinit_error=True,
             runtime_env={"env_vars": {"PYTHONPATH": path}})
    output = output.resolve()

    def trial(params: dict[str, Any]) -> None:
        result = seed_trial(config, output, validation_episodes, episodes, int(params["seed"]))
        tune.report({"nominal_success": result["nominal"]["success"], "robot_success": result["robot"]["success"]})

    try:
        tune.Tuner(tune.with_resources(trial, {"cpu": 1}), param_space={"seed": tune.grid_search(seeds)},
                   tune_config=tune.TuneConfig(max_concurrent_trials=workers),
                   run_config=tune.RunConfig(name="sweep", storage_path=str(output / "tune"), verbose=0)).fit()
    finally:
        ray.shutdown()
    return [json.loads((output / f"seed_{s}" / "trial.json").read_text()) for s in seeds]


def iqm_interval(values: list[float]) -> tuple[float, float, float]:
    """Interquartile mean of ``values`` and its 95% percentile-bootstrap interval."""
    x = np.asarray(values, dtype=float)
    iqm = float(stats.trim_mean(x, 0.25))
    if len(x) < 2 or np.all(x == x[0]):
        return iqm, iqm, iqm
    boot = stats.bootstrap((x,), lambda s, axis=-1: stats.trim_mean(s, 0.25, axis=axis), confidence_level=0.95,
                           n_resamples=10_000, method="percentile", random_state=0)
    return iqm, float(boot.confidence_interval.low), float(boot.confidence_interval.high)


def table(results: list[dict[str, Any]], seeds: list[int], episodes: int) -> str:
    """The markdown table of a sweep."""
    lines = ["| seed | success, default env | success, robot distribution | success, stress | laps (default) | half lap [s] "
             "| mean abs u [N m] | time slipping | time in flight | time slipping, stress |", "|---|---|---|---|---|---|---|---|---|---|"]
    for seed, r in zip(seeds, results):
        n, b, st = r["nominal"], r["robot"], r["stress"]
        lines.append(f"| {seed} | {100 * n['success']:.0f}% | {100 * b['success']:.0f}% | {100 * st['success']:.0f}% | "
                     f"{n['laps']:.2f} | {n['half_lap_s']:.2f} | {n['mean_abs_u']:.4f} | {100 * n['slip_fraction']:.1f}% | "
                     f"{100 * n['flight_fraction']:.1f}% | {100 * st['slip_fraction']:.1f}% |")
    for key, label, _ in DISTRIBUTIONS:
        iqm, lo, hi = iqm_interval([r[key]["success"] for r in results])
        lines.append(f"\nIQM success, {label}: {100 * iqm:.1f}% (95% bootstrap interval {100 * lo:.1f}-{100 * hi:.1f}%), "
                     f"{len(results)} seeds x {episodes} test episodes")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", type=Path, default=ppo.DEFAULT_CONFIG)
    parser.add_argument("--seeds", type=int, default=5, help="number of training seeds")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2, help="parallel processes (default: the 2 cores)")
    parser.add_argument("--total-timesteps", type=int, help="override the config's total_timesteps")
    parser.add_argument("--output", type=Path, default=Path("runs/sweep"))
    parser.add_argument("--episodes", type=int, default=100, help="test episodes per seed and distribution")
    parser.add_argument("--validation-episodes", type=int, default=50, help="validation episodes per checkpoint")
    parser.add_argument("--backend", choices=["local", "ray"], default="local", help="local processes (default) or Ray Tune trials")
    parser.add_argument("--address", help="with --backend ray: a Ray cluster to join (default: Ray embedded here)")
    args = parser.parse_args(argv)
    config = ppo.load_config(args.config)
    if args.total_timesteps is not None:
        config["total_timesteps"] = args.total_timesteps
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    args.output.mkdir(parents=True, exist_ok=True)
    if args.backend == "ray":
        results = run_on_ray(config, seeds, args.output, args.validation_episodes, args.episodes, args.workers, args.address)
    else:
        # spawned, not forked: the parent may hold threads (JAX's, torch's) that a fork breaks
        with ProcessPoolExecutor(args.workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            folders = list(pool.map(train_seed, [config] * len(seeds), seeds, [args.output] * len(seeds)))
            results = list(pool.map(test_seed, folders, [args.validation_episodes] * len(seeds), [args.episodes] * len(seeds)))
    text = table(results, seeds, args.episodes)
    print(text)
    (args.output / "sweep.md").write_text(text + "\n")
    (args.output / "sweep.json").write_text(json.dumps({"config": str(args.config), "seeds": seeds, "results": results}, indent=2))


if __name__ == "__main__":
    main()
