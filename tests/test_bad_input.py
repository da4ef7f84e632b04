"""Bad input gets a clear TypeError or ValueError (or Gymnasium's ResetNeeded) that names the
argument: each case the client audit found, one test each."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded

import butterfly_gym  # noqa: F401  (registers the env)
from butterfly_gym import plates

ENV_ID = "ButterflyRoll-v0"


@pytest.mark.parametrize("period", [0, 1e-320, -0.01, 2.0])
@pytest.mark.parametrize("vector", [False, True])
def test_control_period_out_of_range_is_named(period, vector):
    with pytest.raises(ValueError, match="control_period"):
        if vector:
            gym.make_vec(ENV_ID, num_envs=2, control_period=period)
        else:
            gym.make(ENV_ID, control_period=period)


@pytest.mark.parametrize("name", ["max_episode_steps", "num_threads"])
@pytest.mark.parametrize("value, error", [(-1, ValueError), (0, ValueError), (1.5, TypeError), ("2", TypeError)])
def test_vector_counts_are_checked_by_name(name, value, error):
    from butterfly_gym.sb3 import ButterflyVecEnv

    with pytest.raises(error, match=name):
        gym.make_vec(ENV_ID, num_envs=2, **{name: value})
    with pytest.raises(error, match=name):
        ButterflyVecEnv(num_envs=2, **{name: value})


@pytest.mark.parametrize("speed", ["fast", True, [2.0]])
def test_target_speed_must_be_a_real_number(speed):
    with pytest.raises(TypeError, match="target_speed"):
        gym.make(ENV_ID, target_speed=speed)


def test_robot_ranges_plates_must_be_a_list():
    with pytest.raises(TypeError, match="robot_ranges\\['plates'\\]"):
        gym.make(ENV_ID, domain_randomization="robot", robot_ranges={"plates": plates.Butterfly()})


@pytest.mark.parametrize("seed, error", [(1.5, TypeError), ([1, 2, 3], ValueError), ([1, "a"], TypeError), (True, TypeError)])
def test_vector_reset_seed_is_checked(seed, error):
    env = gym.make_vec(ENV_ID, num_envs=2)
    with pytest.raises(error, match="seed"):
        env.reset(seed=seed)


def test_action_history_names_the_wrong_number_of_actions():
    from butterfly_gym.sb3 import ButterflyVecEnv, VecActionHistory

    venv = VecActionHistory(ButterflyVecEnv(num_envs=3), 2)
    venv.reset()
    with pytest.raises(ValueError, match="action must have shape \\(3, 1\\)"):
        venv.step(np.zeros((2, 1), dtype=np.float32))


def test_transverse_lqr_checks_direction_and_half_lap():
    from butterfly_gym.controllers import TransverseLQR

    with pytest.raises(ValueError, match="direction"):
        TransverseLQR(direction=0)
    with pytest.raises(ValueError, match="half_lap = 0.01 is invalid"):
        TransverseLQR(half_lap=0.01)


def test_run_episodes_needs_a_step_limit():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[1] / "train"))
    from evaluation import run_episodes

    with pytest.raises(TypeError, match="max_episode_steps"):
        run_episodes(None, 1, {}, max_episode_steps=None)
    with pytest.raises(ValueError, match="count"):
        run_episodes(None, 0, {})


def test_stepping_before_reset_or_after_the_end_raises_reset_needed():
    env = gym.make(ENV_ID).unwrapped
    with pytest.raises(ResetNeeded, match="reset"):
        env.step(np.zeros(1, dtype=np.float32))
    env.reset(seed=0)
    terminated = False
    for _ in range(2000):
        _, _, terminated, _, _ = env.step(np.ones(1, dtype=np.float32))
        if terminated:
            break
    assert terminated, "full torque should throw the ball off"
    with pytest.raises(ResetNeeded, match="reset"):
        env.step(np.zeros(1, dtype=np.float32))
    env.reset(seed=1)
    env.step(np.zeros(1, dtype=np.float32))


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_the_vector_env_says_its_autoreset_mode_as_gymnasiums_vector_envs_do(mode):
    from gymnasium.vector import AutoresetMode

    env = gym.make_vec(ENV_ID, num_envs=2, autoreset_mode=mode)
    assert env.autoreset_mode == AutoresetMode(mode) == env.metadata["autoreset_mode"]
    sync = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="sync", vector_kwargs={"autoreset_mode": AutoresetMode(mode)})
    assert sync.autoreset_mode == env.autoreset_mode
