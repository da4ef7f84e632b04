"""ButterflyRoll-v0 is a contract: its trajectories stay bit for bit as they were when the model
terms of the real robot (rolling resistance, torque bias) were added with defaults that keep them
off. The digests were recorded by this file's rollouts on the code before those terms (commit
6993d2a), on the machine kind CI runs on (x86-64, the Rust toolchain's libm); a change of any bit
of an observation or reward changes them."""

import hashlib

import gymnasium as gym
import numpy as np
import pytest

import butterfly_gym  # noqa: F401  (registers the env)

V0_DIGESTS = {
    "default": "60dc2e1d7041b78bd8dd2d361dcc0fb1a3524575f3647997191c1c4314af4ab1",
    "raw": "936209049aab0af874410f7d16ee0ec9f092a2d60e04bc4cb5f6aae9f9b05743",
    "robot": "75122d79ddb66763fe722894aff0592673036a1a15fcd0a832b4748493a54a83",
    "noise_latency": "ea2b0b9c957fb0d2fea8a4d33529c2e451b5249aed578755174ba2e8d8ecd8e8",
}
VECTOR_DIGEST = "2e6a0b5376923ad2e0d8a83ab5e2cc90b2dab8a77c11a0fb09a50f8a1790b97b"
CASES = {
    "default": {},
    "raw": {"observation_mode": "raw"},
    "robot": {"domain_randomization": "robot"},
    "noise_latency": {"observation_noise": 1.0, "latency": 2, "domain_randomization": True},
}


def single_digest(kwargs, seed=11, steps=400):
    env = gym.make("ButterflyRoll-v0", **kwargs)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(5)
    h = hashlib.sha256(np.asarray(obs).tobytes())
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(rng.uniform(-1, 1, size=1).astype(np.float32))
        h.update(np.asarray(obs).tobytes())
        h.update(np.float64(reward).tobytes())
        if terminated or truncated:
            obs, _ = env.reset()
            h.update(np.asarray(obs).tobytes())
    return h.hexdigest()


@pytest.mark.parametrize("case", sorted(CASES))
def test_v0_single_env_trajectories_are_unchanged_bit_for_bit(case):
    assert single_digest(CASES[case]) == V0_DIGESTS[case]


def test_v0_vector_env_trajectories_are_unchanged_bit_for_bit():
    env = gym.make_vec("ButterflyRoll-v0", num_envs=4, domain_randomization="robot")
    obs, _ = env.reset(seed=3)
    rng = np.random.default_rng(6)
    h = hashlib.sha256(obs.tobytes())
    for _ in range(200):
        obs, rewards, _, _, _ = env.step(rng.uniform(-1, 1, size=(4, 1)).astype(np.float32))
        h.update(obs.tobytes())
        h.update(rewards.tobytes())
    assert h.hexdigest() == VECTOR_DIGEST
