"""The Ray path (the ``ray`` extra; skipped without it): RLlib PPO on the native batch, its
exported policy in ``train/evaluate.py``, and the seed sweep as Ray Tune trials."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from butterfly_gym import policies

pytest.importorskip("ray.rllib")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "train"))

from test_train import small_config  # noqa: E402

import ppo  # noqa: E402


def run(*args: str) -> None:
    """A training script in its own process (Ray's warnings stay out of pytest's)."""
    subprocess.run([sys.executable, *args], cwd=ROOT, check=True, capture_output=True, timeout=600)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("rllib")
    run("train/rllib_ppo.py", "--iterations", "2", "--env-runners", "2", "--output", str(out), "--episodes", "2")
    return out


def test_rllib_smoke_writes_a_checkpoint_an_export_and_a_test_row(trained):
    assert (trained / "checkpoint_final").is_dir() and (trained / "policy.npz").exists()
    summary = json.loads((trained / "summary.json").read_text())
    assert summary["iterations"] == 2 and summary["env_steps"] >= 2 * 4096
    # the policy chosen on validation episodes among the exported checkpoints
    assert summary["selected"]["checkpoint"] == "checkpoint_final" and (trained / "checkpoint_final" / "policy.npz").exists()
    results = json.loads((trained / "results.json").read_text())
    # two iterations of training do not roll 3 laps without a drop
    assert results["episodes"] == 2 and results["success"] == 0.0
    run("train/evaluate.py", "--policy", str(trained), "--episodes", "2", "--out", str(trained / "eval"))
    assert len(json.loads((trained / "eval" / "results.json").read_text())) == 2


@pytest.mark.filterwarnings("ignore")
def test_exported_policy_gives_the_rl_modules_actions(trained):
    import torch
    from ray.rllib.core.rl_module.rl_module import RLModule

    module = RLModule.from_checkpoint(str(trained / "checkpoint_final" / "learner_group" / "learner" / "rl_module" / "default_policy"))
    obs = np.random.default_rng(0).uniform(-1.0, 1.0, (16, 13)).astype(np.float32)
    with torch.no_grad():
        expected = module.forward_inference({"obs": torch.as_tensor(obs)})["action_dist_inputs"].numpy()
    ours = policies.load(trained).net(obs)
    assert ours.shape == expected.shape
    assert np.allclose(ours, expected, rtol=1e-5, atol=1e-6)


def test_sweep_runs_its_seeds_as_tune_trials(tmp_path):
    (tmp_path / "small.yaml").write_text(ppo.yaml.safe_dump(small_config()))
    run("train/sweep.py", "--backend", "ray", "--config", str(tmp_path / "small.yaml"), "--seeds", "2", "--workers", "2",
        "--output", str(tmp_path / "sweep"), "--episodes", "2", "--validation-episodes", "2")
    result = json.loads((tmp_path / "sweep" / "sweep.json").read_text())
    assert result["seeds"] == [0, 1] and [r["nominal"]["episodes"] for r in result["results"]] == [2, 2]
    assert (tmp_path / "sweep" / "tune").is_dir() and "IQM success" in (tmp_path / "sweep" / "sweep.md").read_text()


def test_throughput_compares_env_runners_with_the_native_batch():
    done = subprocess.run([sys.executable, "train/rllib_ppo.py", "--throughput", "--env-runners", "2", "--envs-per-runner", "4"],
                          cwd=ROOT, check=True, capture_output=True, text=True, timeout=600)
    rates = json.loads(done.stdout.strip().splitlines()[-1])
    assert rates["rllib_env_steps_per_s"] > 0 and rates["native_batch_env_steps_per_s"] > 0
    assert rates["per_runner_over_native"] == pytest.approx(rates["rllib_per_runner"] / rates["native_batch_env_steps_per_s"])


def test_the_sampling_profile_splits_an_env_runners_time():
    done = subprocess.run([sys.executable, "train/rllib_ppo.py", "--profile", "--envs-per-runner", "4"],
                          cwd=ROOT, check=True, capture_output=True, text=True, timeout=600)
    profile = json.loads(done.stdout.strip().splitlines()[-1])
    assert profile["env_steps"] >= 20_000 and profile["steps_per_s"] > profile["steps_per_s_profiled"] > 0
    # the loop's time is the calls it makes and its own lines, the native batch's step among them
    assert sum(profile["calls"].values()) == pytest.approx(1.0, abs=0.02)
    assert 0.0 < profile["native_batch_step_share"] < 1.0
