"""``butterfly_gym.policies``: a saved policy run with numpy gives the training framework's own
actions, with its normalization, action history and frame stack, through episode ends."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from butterfly_gym import policies

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "train"))

import ppo  # noqa: E402


def sb3_against_ours(folder: Path, config: dict, steps: int, num_envs: int = 3):
    """SB3's (or sbx's, as the config says) deterministic actions on the training's wrappers (loaded normalization, not
    updating) beside the exported policy's on the raw observations, stepped with SB3's."""
    from stable_baselines3.common.vec_env import VecNormalize

    model = policies.algorithm(config.get("library", "sb3")).load(folder / "model.zip", device="cpu")
    venv = VecNormalize.load(str(folder / "vecnormalize.pkl"), ppo.make_env(config, num_envs, seed=77))
    venv.training, venv.norm_reward = False, False
    raw = venv.unwrapped
    policy = policies.load(folder)
    obs, ends, worst = venv.reset(), 0, 0.0
    for _ in range(steps):
        theirs, _ = model.predict(obs, deterministic=True)
        ours = policy(raw._buffers.obs)
        worst = max(worst, float(np.abs(ours - np.clip(theirs, -1, 1)).max()))
        obs, _, dones, _ = venv.step(theirs)
        policy.reset(dones)
        ends += int(dones.sum())
    return worst, ends


@pytest.mark.parametrize("model", ["ppo_default", "ppo_fast"])
def test_the_committed_model_acts_as_sb3_does(model):
    folder = ROOT / "models" / model
    config = ppo.load_config(folder / "config.yaml")
    config["env"]["max_episode_steps"] = 40
    worst, ends = sb3_against_ours(folder, config, 130)
    assert ends >= 9, "episode ends not exercised"
    # float32 matrix products in another order: a few ulps of the actions
    assert worst < 1e-5, worst


@pytest.mark.slow
def test_a_stacked_privileged_model_acts_as_sb3_does(tmp_path):
    config = ppo.load_config(ppo.DEFAULT_CONFIG)
    config.update(total_timesteps=512, checkpoint_every_steps=512)
    config["env"].update(num_envs=2, max_episode_steps=40, frame_stack=2, action_history=2, privileged=True)
    config["ppo"].update(n_steps=128, batch_size=128, n_epochs=1, policy="PrivilegedCriticPolicy")
    config["eval"].update(every_steps=512, episodes=2)
    ppo.train(config, tmp_path, progress_bar=False)
    assert (tmp_path / "policy.npz").exists()
    worst, ends = sb3_against_ours(tmp_path, config, 100)
    assert ends >= 6 and worst < 1e-5, (worst, ends)


def test_a_loaded_policy_runs_without_torch_or_sb3():
    code = ("import sys, numpy as np; from butterfly_gym import policies; "
            "p = policies.load('models/ppo_default'); a = p(np.zeros(13, np.float32)); "
            "assert a.shape == (1,) and -1 <= a[0] <= 1; "
            "assert not {'torch', 'stable_baselines3'} & set(sys.modules), sorted(sys.modules)")
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True, timeout=120)


def test_load_names_what_is_missing(tmp_path):
    with pytest.raises(FileNotFoundError, match="policy.npz does not exist"):
        policies.load(tmp_path)
    (tmp_path / "model.zip").write_bytes(b"")
    with pytest.raises(FileNotFoundError, match="policies export"):
        policies.load(tmp_path)


def test_a_policy_steps_one_by_one_as_it_acts_and_records_the_actions_taken():
    """``stack`` then ``act`` is ``__call__``; ``act(record=False)`` and ``record`` of other
    actions put those in the action history instead (a teacher labelling a student's rollout)."""
    rng = np.random.default_rng(2)
    layers = [(rng.normal(size=(8, 2 * (5 + 2))), rng.normal(size=8), "tanh"), (rng.normal(size=(1, 8)), rng.normal(size=1), "none")]
    make = lambda: policies.Policy(policies.Mlp(layers), action_history=2, frame_stack=2)  # noqa: E731
    whole, parts, labeller = make(), make(), make()
    taken = rng.uniform(-1, 1, size=(6, 3, 1)).astype(np.float32)
    for step in range(6):
        obs = rng.normal(size=(3, 5))
        assert np.array_equal(whole(obs), parts.act(*parts.stack(obs)))
        labeller.act(*labeller.stack(obs), record=False)
        labeller.record(taken[step])
    assert np.array_equal(labeller._history, taken[-2:, :, 0].T)
    assert not np.array_equal(whole._history, labeller._history)
