"""The asymmetric actor-critic: VecPhysics gives the critic each episode's physics, the actor of
PrivilegedCriticPolicy never reads them."""

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO

from butterfly_gym.sb3 import PHYSICS_NAMES, ButterflyVecEnv, PrivilegedCriticPolicy, VecPhysics

ROBOT = {"domain_randomization": "robot"}


def drawn(env: ButterflyVecEnv, index: int) -> np.ndarray:
    """Episode ``index``'s physics from the batch's own accessors, in PHYSICS_NAMES' units."""
    p = env._batch.simulator(index).params
    return np.array([p.frame_inertia * 1e3, p.friction_static, p.friction_kinetic, p.restitution, p.frame_coulomb * 1e3,
                     p.ball_mass * 1e3, env._batch.max_torque(index) * 1e3, env._batch.latency(index),
                     env._batch.observation_noise(index)], dtype=np.float32)


def test_physics_follow_each_episode_and_terminal_observations_keep_the_finished_one():
    base = ButterflyVecEnv(3, max_episode_steps=4, **ROBOT)
    env = VecPhysics(base)
    env.seed(7)
    obs = env.reset()
    k = len(PHYSICS_NAMES)
    assert env.observation_space.shape == (base.observation_space.shape[0] + k,)
    for i in range(3):
        np.testing.assert_array_equal(obs[i, -k:], drawn(base, i))
    assert len({tuple(row) for row in obs[:, -k:]}) == 3, "each episode draws its own physics"
    before = obs[:, -k:].copy()
    for _ in range(4):
        obs, _, dones, infos = env.step(np.zeros((3, 1)))
    assert dones.all()
    for i in range(3):
        np.testing.assert_array_equal(infos[i]["terminal_observation"][-k:], before[i])
        np.testing.assert_array_equal(obs[i, -k:], drawn(base, i))
        assert not np.array_equal(obs[i, -k:], before[i])
    # the nominal robot: the env's own parameters, no delay, no noise
    nominal = VecPhysics(ButterflyVecEnv(1))
    row = nominal.reset()[0, -k:]
    np.testing.assert_allclose(row[[1, 2, 7, 8]], [nominal.base.config.params.friction_static,
                                                   nominal.base.config.params.friction_kinetic, 0, 0], rtol=1e-6)


def test_physics_need_the_native_vec_env():
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv

    with pytest.raises(TypeError, match="ButterflyVecEnv"):
        VecPhysics(DummyVecEnv([lambda: gym.make("ButterflyRoll-v0")]))


def test_the_actor_never_reads_the_physics_and_the_critic_does():
    env = VecPhysics(ButterflyVecEnv(2, **ROBOT))
    model = PPO(PrivilegedCriticPolicy, env, n_steps=16, batch_size=16, seed=0, device="cpu")
    policy = model.policy
    obs = torch.as_tensor(env.reset())
    other = obs.clone()
    other[:, -len(PHYSICS_NAMES):] = torch.randn(2, len(PHYSICS_NAMES)) * 10
    with torch.no_grad():
        a, b = policy.get_distribution(obs), policy.get_distribution(other)
        torch.testing.assert_close(a.distribution.mean, b.distribution.mean, rtol=0, atol=0)
        assert not torch.allclose(policy.predict_values(obs), policy.predict_values(other))
    model.learn(32)  # trains end to end: rollout, advantages on the critic's view, update
    with pytest.raises(ValueError, match="privileged"):
        PrivilegedCriticPolicy(env.observation_space, env.action_space, lambda _: 3e-4, privileged=-1)
