"""Time to target per trainer and seed: ``train/ppo.py`` of the source checkout, run for each
training configuration and seed in its own process with the time-to-target check on (every
``CHECK_EVERY`` steps, 50 validation episodes of the robot distribution and of its stress end;
``train/target.py``), stopped when both targets are first reached or at the configuration's
step budget. Beside it, in the same run, the native batch's own stepping rate on one thread
(random actions, the training's env arguments and batch size), against which the end-to-end
training rate is given as a share.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

#: The source checkout's training scripts and configurations.
TRAIN = Path(__file__).resolve().parents[1] / "train"
#: The trainers compared: SB3 on the baseline's configuration, sbx on the fast one.
TRAINERS = {"sb3": TRAIN / "configs" / "ppo_default.yaml", "sbx": TRAIN / "configs" / "ppo_fast.yaml"}
#: Env steps between two checks of the target.
CHECK_EVERY = 250_000


def native_rate(config: dict[str, Any], seconds: float = 3.0) -> float:
    """Env steps per second of the native batch alone on one thread, with the configuration's
    env arguments and number of envs, under uniform random actions (episodes restarting)."""
    from butterfly_gym import MAX_EPISODE_STEPS
    from butterfly_gym.sb3 import ButterflyVecEnv

    env = config["env"]
    venv = ButterflyVecEnv(env["num_envs"], max_episode_steps=env.get("max_episode_steps", MAX_EPISODE_STEPS), num_threads=1,
                           **env.get("kwargs", {}))
    venv.seed(0)
    venv.reset()
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, size=(64, venv.num_envs, 1)).astype(np.float32)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        venv.step(actions[steps % 64])
        steps += 1
    return steps * venv.num_envs / (time.perf_counter() - start)


def run(config_path: Path, seed: int, output: Path | None = None, check_every: int = CHECK_EVERY) -> dict[str, Any]:
    """One training run into ``output`` (kept; a temporary folder when None), checked against the
    target every ``check_every`` steps and trained on to the config's budget (its final policy
    is the budget's end, the time to target the first check that met it): its ``summary.json``
    (see ``train/ppo.py``)."""
    if not config_path.exists():
        raise FileNotFoundError(f"the train section runs {config_path}: run it from a source checkout")
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) if output is None else Path(output)
        cmd = [sys.executable, str(TRAIN / "ppo.py"), "--config", str(config_path), "--seed", str(seed), "--target-every",
               str(check_every), "--keep-training", "--output", str(out), "--no-progress-bar"]
        subprocess.run(cmd, check=True, cwd=TRAIN, capture_output=True, text=True)
        return json.loads((out / "summary.json").read_text())


def table(seeds: int = 5, trainers: list[str] | None = None, output: Path | None = None) -> dict[str, Any]:
    """For each trainer of :data:`TRAINERS` (those named in ``trainers``, or all): per seed the
    time [s] and steps to the target (None where the budget ended first), the training's steps
    per second and where its time went; the native batch's own one-thread rate for its env
    settings. With ``output``, each run is kept in ``output/TRAINER/seed_S``."""
    import yaml

    results: dict[str, Any] = {}
    for label in TRAINERS if trainers is None else trainers:
        path = TRAINERS[label]
        config = yaml.safe_load(path.read_text())
        runs = []
        for seed in range(seeds):
            summary = run(path, seed, None if output is None else Path(output) / label / f"seed_{seed}")
            reached = summary["time_to_target"]
            runs.append({"seed": seed, "seconds": None if reached is None else reached["seconds"],
                         "steps": None if reached is None else reached["steps"], "steps_per_second": summary["steps_per_second"],
                         "split_seconds": summary["split_seconds"], "trained_seconds": summary["seconds"]})
        results[label] = {"runs": runs, "native_steps_per_second": native_rate(config)}
    return results
