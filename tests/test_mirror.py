"""The mirror symmetry (``butterfly_gym.mirror``): the simulator's mirror images move alike under
opposite torques, ``VecMirror`` shows a policy every backward command mirrored, and a saved
policy run through ``policies.Policy(mirror=True)`` sees what it saw in training."""

import gymnasium as gym
import numpy as np
import pytest

import butterfly_gym  # noqa: F401
from butterfly_gym import mirror, policies
from butterfly_gym.sb3 import ButterflyVecEnv, VecActionHistory, VecMirror

ID = "ButterflyRoll-v0"


@pytest.mark.parametrize("mode", ["raw", "encoded", "sensors"])
def test_mirror_images_move_alike_under_opposite_torques(mode):
    # no camera noise: the same draws would not be mirror images
    kwargs = {"observation_mode": mode, **({"camera_noise": 0.0} if mode == "sensors" else {})}
    a, b = gym.make(ID, **kwargs), gym.make(ID, **kwargs)
    obs_a, info = a.reset(seed=3)
    q, qd = info["q"], info["qd"]
    flip = np.array([-1.0, 1.0, -1.0, -1.0])
    obs_b, _ = b.reset(seed=3, options={"state": (q * flip, qd * flip)})
    factors = np.asarray(mirror.OBSERVATION_SIGNS[mode], dtype=np.float64)
    rng = np.random.default_rng(0)
    for _ in range(300):
        np.testing.assert_allclose(obs_b, obs_a * factors, atol=2e-6 if mode != "raw" else 1e-9)
        u = rng.uniform(-0.5, 0.5, 1).astype(np.float32)
        obs_a, _, done_a, _, info_a = a.step(u)
        obs_b, _, done_b, _, info_b = b.step(-u)
        np.testing.assert_allclose(info_b["q"], info_a["q"] * flip, atol=1e-9)
        assert done_a == done_b
        if done_a:
            break


def test_vec_mirror_shows_forward_commands_only_and_mirrors_actions_back():
    kwargs = {"command_speeds": (2.0, 4.0), "command_period": 0.2, "direction": "both", "observation_mode": "raw"}
    plain = VecActionHistory(ButterflyVecEnv(4, **kwargs), 2)
    wrapped = VecMirror(VecActionHistory(ButterflyVecEnv(4, **kwargs), 2), mirror.signs("raw", 2), mirror.command_column("raw", 2))
    plain.seed(7)
    wrapped.seed(7)
    raw, seen = plain.reset(), wrapped.reset()
    factors, column = mirror.signs("raw", 2), mirror.command_column("raw", 2)
    rng = np.random.default_rng(1)
    flipped_any = False
    for _ in range(100):
        back = raw[:, column] < 0
        flipped_any |= back.any()
        np.testing.assert_array_equal(seen, np.where(back[:, None], raw * factors, raw))
        assert np.all(seen[:, column] >= 0)
        a = rng.uniform(-1, 1, (4, 1)).astype(np.float32)
        seen, *_ = wrapped.step(a)
        raw, *_ = plain.step(np.where(back[:, None], -a, a))
    assert flipped_any


def test_a_mirrored_policy_sees_and_acts_as_in_training():
    kwargs = {"command_speeds": (2.0, 2.0), "direction": "backward", "observation_mode": "raw"}

    class Recorder:
        input_dim = 3 * (8 + 1 + 2)

        def __init__(self):
            self.seen = []

        def __call__(self, x):
            self.seen.append(x.copy())
            return np.full((x.shape[0], 1), 0.25)

    net = Recorder()
    policy = policies.Policy(net, action_history=2, frame_stack=3, env_kwargs=kwargs, mirror=True)
    env = gym.make(ID, **kwargs)
    obs, _ = env.reset(seed=2)
    frames = []
    for t in range(5):
        action = policy(obs)
        # a backward command: the action mirrored back, the observation the net saw mirrored
        assert action[0] == np.float32(-0.25)
        history = [0.0] * max(0, 2 - t) + [-0.25] * min(t, 2)
        frames.append(np.concatenate([obs, history]))
        stack = np.concatenate(([np.zeros(11)] * 3 + frames)[-3:])
        np.testing.assert_allclose(net.seen[-1][0], stack * mirror.signs("raw", 2, 3), rtol=1e-6)
        obs, *_ = env.step(action)
    with pytest.raises(ValueError, match="command_speeds"):
        policies.Policy(net, mirror=True)


def test_a_saved_policy_trained_mirrored_loads_mirrored(tmp_path):
    import yaml

    kwargs = {"command_speeds": [2.0, 2.0], "direction": "backward", "observation_mode": "raw"}
    # an actor that pushes with R_c' (entry 5 of the newest frame's 11), which the mirror keeps:
    # its action is mirrored back, so a backward command gets the opposite push
    weight = np.zeros((1, 3 * 11), dtype=np.float32)
    weight[0, -11 + 5] = 1.0
    policies.save(tmp_path / "policy.npz", [(weight, np.zeros(1, dtype=np.float32), "none")])
    config = {"env": {"action_history": 2, "frame_stack": 3, "mirror": True, "kwargs": kwargs}}
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config))
    policy = policies.load(tmp_path)
    assert policy.mirror
    env = gym.make(ID, **kwargs)
    obs, _ = env.reset(seed=4)
    action = policy(obs)
    obs, *_ = env.step(action)
    action = policy(obs)
    assert obs[5] != 0.0 and action[0] == pytest.approx(np.clip(-obs[5], -1, 1), rel=1e-5)


@pytest.mark.parametrize("direction", ["forward", "backward"])
def test_the_committed_command_policy_rolls_a_held_command_either_way(direction):
    from pathlib import Path

    policy = policies.load(Path(__file__).parent.parent / "models" / "ppo_command")
    assert policy.mirror
    env = gym.make(ID, **{**policy.env_kwargs, "command_speeds": (2.5, 2.5), "command_period": None, "direction": direction})
    obs, info = env.reset(seed=1_000_000)
    policy.reset()
    start = info["q"][2]
    for _ in range(500):
        obs, _, terminated, truncated, info = env.step(policy(obs))
        assert not terminated
    # 5 s at 2.5 rad/s is 12.5 rad along the commanded direction; it rolls at 1.02 of it
    progress = (info["q"][2] - start) * (1 if direction == "forward" else -1)
    assert 0.9 * 12.5 < progress < 1.15 * 12.5
