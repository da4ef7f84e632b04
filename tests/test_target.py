"""The time-to-target check and the training's time split (train/target.py), for SB3 and sbx."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from butterfly_gym import policies

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "train"))

import ppo  # noqa: E402
import target  # noqa: E402

LIBRARIES = ["sb3", "sbx"]


def small_config(library: str, total: int = 4096) -> dict:
    config = ppo.load_config(ppo.DEFAULT_CONFIG)
    config.update(library=library, total_timesteps=total, checkpoint_every_steps=10**9)
    config["env"].update(num_envs=4, max_episode_steps=100)
    config["ppo"].update(n_steps=128, batch_size=256, n_epochs=1)
    config["eval"].update(every_steps=10**9, episodes=2)
    return config


@pytest.mark.parametrize("library", LIBRARIES)
def test_current_policy_acts_as_the_model_does(library):
    """The numpy policy a check runs gives the library's own deterministic action on the
    normalized observation, to float32 rounding."""
    from stable_baselines3.common.vec_env import VecNormalize

    config = small_config(library)
    config["env"]["action_history"] = 0
    env = VecNormalize(ppo.make_env(config, 4, 0))
    model = policies.algorithm(library)("MlpPolicy", env, seed=0, n_steps=64, batch_size=64, n_epochs=1, device="cpu",
                                    policy_kwargs=config["ppo"]["policy_kwargs"])
    model.learn(512)  # moves the weights and the normalization away from their start
    policy = target.current_policy(model, config)
    obs = env.get_original_obs()
    ours = policy(obs)
    theirs, _ = model.predict(env.normalize_obs(obs), deterministic=True)
    assert np.abs(ours - np.clip(theirs, -1.0, 1.0)).max() <= 1e-5


@pytest.mark.slow
@pytest.mark.parametrize("library", LIBRARIES)
def test_training_stops_at_the_first_check_that_reaches_the_target(tmp_path, library):
    config = small_config(library)
    config["target"] = {"every_steps": 1024, "episodes": 2, "target": {"robot": 0.0, "stress": 0.0}}
    ppo.train(config, tmp_path, progress_bar=False)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert len(summary["checks"]) == 1 and summary["time_to_target"] == summary["checks"][0]
    first = summary["checks"][0]
    # a check comes at the first rollout's end at or past every_steps (512 steps per rollout)
    assert first["steps"] == 1024 and summary["timesteps"] == 1024
    assert 0.0 < first["seconds"] <= summary["seconds"] and summary["checks_seconds"] > 0.0
    assert (tmp_path / "policy.npz").exists()


def test_keep_training_records_the_target_and_trains_on_to_the_budget(tmp_path):
    import yaml

    config = small_config("sb3", total=3072)
    config["target"] = {"episodes": 2, "target": {"robot": 0.0, "stress": 0.0}}
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(config))
    ppo.main(["--config", str(path), "--target-every", "1024", "--keep-training", "--output", str(tmp_path / "run"), "--no-progress-bar"])
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["time_to_target"] == summary["checks"][0] and summary["time_to_target"]["steps"] == 1024
    assert summary["timesteps"] == 3072 and [c["steps"] for c in summary["checks"]] == [1024, 2048, 3072]


def test_keep_training_needs_a_target(tmp_path):
    with pytest.raises(ValueError, match="--keep-training needs"):
        ppo.main(["--keep-training", "--output", str(tmp_path)])


@pytest.mark.slow
def test_a_target_out_of_reach_checks_until_the_budget_ends(tmp_path):
    config = small_config("sb3", total=3072)
    # 3 laps in a 1 s episode are out of reach
    config["target"] = {"every_steps": 1024, "episodes": 2, "target": {"robot": 1.0, "stress": 0.0}}
    ppo.train(config, tmp_path, progress_bar=False)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["time_to_target"] is None and summary["timesteps"] == 3072
    assert [c["steps"] for c in summary["checks"]] == [1024, 2048, 3072]
    seconds = [c["seconds"] for c in summary["checks"]]
    assert seconds == sorted(seconds) and all(0.0 <= c["robot"] <= 1.0 for c in summary["checks"])


@pytest.mark.slow
@pytest.mark.parametrize("library", LIBRARIES)
def test_the_time_split_accounts_for_the_training_time(tmp_path, library):
    ppo.train(small_config(library, total=2048), tmp_path, progress_bar=False)
    summary = json.loads((tmp_path / "summary.json").read_text())
    split = summary["split_seconds"]
    assert set(split) == {*target.PARTS, "other"}
    assert all(split[part] > 0.0 for part in target.PARTS) and split["other"] >= 0.0
    assert sum(split.values()) == pytest.approx(summary["seconds"], rel=1e-9)


@pytest.mark.slow
def test_sbx_training_repeats_bit_for_bit(tmp_path):
    """Two sbx runs of one config and seed give the same weights and normalization, here (one
    machine, one set of library versions)."""
    for name in ("a", "b"):
        ppo.train(small_config("sbx", total=2048), tmp_path / name, progress_bar=False)
    with np.load(tmp_path / "a" / "policy.npz") as a, np.load(tmp_path / "b" / "policy.npz") as b:
        assert a.files == b.files and all(np.array_equal(a[k], b[k]) for k in a.files)


def test_bench_names_an_unknown_trainer(capsys):
    from bench.__main__ import main
    from bench.train import TRAINERS

    with pytest.raises(SystemExit):
        main(["--sections", "train", "--trainers", "sbx,nope"])
    err = capsys.readouterr().err
    assert "unknown trainers ['nope']" in err and all(name in err for name in TRAINERS)


def test_every_bench_trainer_config_trains_with_its_library():
    """The train section's configurations exist, and name the library each row says."""
    from bench.train import TRAINERS

    for label, path in TRAINERS.items():
        assert ppo.load_config(path).get("library", "sb3") == label


@pytest.mark.parametrize("kwargs, message", [({"every_steps": 0}, "every_steps"), ({"every_steps": 10, "episodes": 0}, "episodes"),
                                             ({"every_steps": 10, "target": {"robot": 1.5}}, r"target\['robot'\]"),
                                             ({"every_steps": 10, "target": {"nominal": 0.5}}, "one of")])
def test_a_bad_target_is_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        target.TimeToTarget(small_config("sb3"), **kwargs)


def test_an_unknown_library_is_named():
    with pytest.raises(ValueError, match="library must be one of"):
        policies.algorithm("torchrl")


def test_a_bench_rate_table_gives_each_rate_over_its_base():
    from bench.__main__ import rate_table

    lines = rate_table({"base": 40_000.0, "faster": 100_000.0}, "base", ("what", "steps/s", "/ base"))
    assert lines == ["| what | steps/s | / base |", "|---|---|---|", "| base | 40,000 | 1.00 |", "| faster | 100,000 | 2.50 |"]


def test_update_split_times_sbx_whole_update_and_its_compiled_step():
    pytest.importorskip("sbx")
    import yaml

    from bench.train import TRAINERS
    from bench.update import update_split

    config = yaml.safe_load(TRAINERS["sbx"].read_text())
    config["env"]["num_envs"] = 8
    config["ppo"].update(n_steps=16, batch_size=32, n_epochs=2)
    split = update_split(config, rounds=1, steps=3)
    assert split["minibatches per rollout"] == 2 * (8 * 16 // 32) and split["samples per rollout"] == 128
    assert 0.0 < split["compiled step"] < float("inf") and 0.0 < split["train"] < float("inf")
