"""The native vector env's side of Gymnasium's ``VectorEnv`` contract that clients use: the
DISABLED autoreset with ``reset_mask``, ``call``/``get_attr``/``set_attr``, and the errors of
stepping an env that needs a reset."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode

import butterfly_gym  # noqa: F401

ID = "ButterflyRoll-v0"


def test_step_before_reset_raises_in_every_autoreset_mode():
    for mode in AutoresetMode:
        venv = gym.make_vec(ID, num_envs=2, autoreset_mode=mode)
        with pytest.raises(ResetNeeded, match=r"sub-envs \[0, 1\] need a reset"):
            venv.step(np.zeros((2, 1)))


def test_disabled_autoreset_needs_a_masked_reset_and_then_matches_a_single_env():
    limit = 5
    venv = gym.make_vec(ID, num_envs=3, autoreset_mode="Disabled", max_episode_steps=limit)
    assert venv.autoreset_mode == AutoresetMode.DISABLED
    venv.reset(seed=[1, 2, 3])
    for _ in range(limit):
        _, _, term, trunc, _ = venv.step(np.zeros((3, 1)))
    assert trunc.all() and not term.any()
    with pytest.raises(ResetNeeded, match=r"sub-envs \[0, 1, 2\].*reset_mask"):
        venv.step(np.zeros((3, 1)))
    mask = np.array([False, True, False])
    obs, infos = venv.reset(seed=[None, 42, None], options={"reset_mask": mask})
    assert infos["_mode"].tolist() == mask.tolist() and infos["_q"].tolist() == mask.tolist()
    single = gym.make(ID)
    single_obs, single_info = single.reset(seed=42)
    np.testing.assert_array_equal(obs[1], single_obs)
    np.testing.assert_array_equal(infos["q"][1], single_info["q"])
    with pytest.raises(ResetNeeded, match=r"sub-envs \[0, 2\]"):
        venv.step(np.zeros((3, 1)))
    obs, _ = venv.reset(options={"reset_mask": np.array([True, False, True])})
    a = np.full((3, 1), 0.3, dtype=np.float32)
    obs, reward, _, _, infos = venv.step(a)
    single_obs, single_reward, _, _, single_info = single.step(a[1])
    np.testing.assert_array_equal(obs[1], single_obs)
    assert reward[1] == single_reward and infos["energy"][1] == single_info["energy"]


@pytest.mark.parametrize("mask, error, message", [
    ([True, False], TypeError, "numpy bool array"),
    (np.array([1, 0]), TypeError, "numpy bool array"),
    (np.array([True, False, True]), ValueError, r"shape \(2,\)"),
    (np.array([False, False]), ValueError, "at least one True"),
])
def test_reset_mask_is_checked(mask, error, message):
    venv = gym.make_vec(ID, num_envs=2, autoreset_mode="Disabled")
    with pytest.raises(error, match=message):
        venv.reset(options={"reset_mask": mask})


def test_autoreset_mode_is_checked_by_name():
    with pytest.raises(ValueError, match="autoreset_mode = 'sometimes' is invalid"):
        gym.make_vec(ID, num_envs=2, autoreset_mode="sometimes")


def test_call_and_get_attr_give_one_value_per_sub_env():
    venv = gym.make_vec(ID, num_envs=3, render_mode="rgb_array", control_period=0.02, domain_randomization="robot")
    venv.reset(seed=5)
    frames = venv.call("render")
    assert len(frames) == 3 and all(f.ndim == 3 and f.dtype == np.uint8 for f in frames)
    assert venv.get_attr("control_period") == (0.02, 0.02, 0.02)
    assert venv.get_attr("render_mode") == ("rgb_array",) * 3
    assert venv.get_attr("observation_space")[0] == venv.single_observation_space
    torques = venv.call("episode_max_torque")
    singles = [gym.make(ID, domain_randomization="robot") for _ in range(3)]
    for i, env in enumerate(singles):
        env.reset(seed=5 + i)
        assert torques[i] == env.unwrapped.episode_max_torque
        assert venv.call("sensors")[i] == env.unwrapped.sensors
    sims = venv.call("simulator")
    np.testing.assert_array_equal(sims[2].state()[0], singles[2].unwrapped.simulator().state()[0])
    assert gym.make_vec(ID, num_envs=2).call("render") == (None, None)
    with pytest.raises(AttributeError, match="no attribute 'gravity'.*available"):
        venv.get_attr("gravity")


def test_set_attr_changes_the_shared_settings_and_refuses_the_rest():
    venv = gym.make_vec(ID, num_envs=2, domain_randomization="robot")
    venv.set_attr("target_speed", [2.0, 2.0])
    assert venv.get_attr("target_speed") == (2.0, 2.0)
    venv.set_attr("robot_scale", 0.25)
    assert venv.get_attr("robot_scale") == (0.25, 0.25)
    # the reward now tracks 2 rad/s: the same seed and actions as a single env made with it
    venv.reset(seed=9)
    _, reward, _, _, _ = venv.step(np.zeros((2, 1)))
    single = gym.make(ID, target_speed=2.0, domain_randomization="robot", robot_ranges={"scale": 0.25})
    single.reset(seed=9)
    assert reward[0] == single.step(np.zeros(1))[1]
    with pytest.raises(ValueError, match="must be equal"):
        venv.set_attr("target_speed", [1.0, 2.0])
    with pytest.raises(ValueError, match="one value or 2"):
        venv.set_attr("target_speed", [1.0])
    with pytest.raises(ValueError, match=r"robot_scale = 2.0 is invalid: must be a finite number in \[0, 1\]"):
        venv.set_attr("robot_scale", 2.0)
    with pytest.raises(TypeError, match="robot_scale must be a finite number"):
        venv.set_attr("robot_scale", "wide")
    with pytest.raises(AttributeError, match="settable attributes are"):
        venv.set_attr("control_period", 0.02)


def test_set_attr_on_a_calibrated_robot_keeps_the_robot():
    venv = gym.make_vec(ID, num_envs=2, robot="ntnu-2021")
    venv.set_attr("target_speed", 2.5)
    assert venv.get_attr("target_speed") == (2.5, 2.5)
    assert venv.get_attr("params")[0] == gym.make(ID, robot="ntnu-2021").unwrapped.config.params
