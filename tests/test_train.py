"""Smoke test of the training and evaluation scripts: a few thousand steps, save, load, evaluate."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "train"))

import evaluate  # noqa: E402
import ppo  # noqa: E402


@pytest.mark.slow
def test_train_save_load_and_evaluate(tmp_path):
    config = ppo.load_config(ppo.DEFAULT_CONFIG)
    config.update(total_timesteps=4096, checkpoint_every_steps=2048)
    config["env"].update(num_envs=4, max_episode_steps=200)
    config["ppo"].update(n_steps=256, batch_size=256, n_epochs=2)
    config["eval"].update(every_steps=2048, episodes=2)
    out = tmp_path / "run"
    ppo.train(config, out, progress_bar=False)
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "summary.json", "eval/evaluations.npz"):
        assert (out / name).exists(), name
    assert list((out / "checkpoints").glob("*.zip")) and list((out / "tb").iterdir())
    row = evaluate.evaluate("ppo", 2, tmp_path / "eval", policy=out, env_kwargs={"max_episode_steps": 100})
    assert row["episodes"] == 2 and 0.0 <= row["success"] <= 1.0
    for name in ("results.json", "trajectory.png", "phase.png", "learning_curve.png", "episode.gif"):
        assert (tmp_path / "eval" / name).exists(), name


@pytest.mark.parametrize("agent", ["classical", "zero", "random"])
def test_controllers_evaluate(tmp_path, agent):
    row = evaluate.evaluate(agent, 2, tmp_path, env_kwargs={"max_episode_steps": 150})
    assert row["episodes"] == 2 and row["max_abs_u"] <= 0.1 + 1e-12
    if agent == "zero":
        assert row["mean_abs_u"] == 0.0


@pytest.mark.slow
def test_rl_zoo3_trains_with_the_hyperparameters_file(tmp_path):
    import subprocess

    root = Path(__file__).resolve().parents[1]
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "ButterflyRoll-v0", "--gym-packages", "butterfly_gym",
           "--conf-file", str(root / "train" / "hyperparams" / "ppo.yml"), "-n", "600", "--log-folder", str(tmp_path), "--device", "cpu"]
    subprocess.run(cmd, check=True, capture_output=True, text=True, timeout=300)
    assert list((tmp_path / "ppo").glob("ButterflyRoll-v0_*/ButterflyRoll-v0.zip"))


def test_committed_default_model_rolls_the_ball(tmp_path):
    folder = Path(__file__).resolve().parents[1] / "models" / "ppo_default"
    row = evaluate.evaluate("ppo", 2, tmp_path, policy=folder, env_kwargs={"max_episode_steps": 300})
    # 3 s per episode: no drop and well over a half lap (the policy does 1.04 s per half lap)
    assert row["drop"] == 0.0 and row["laps"] > 0.75, row
