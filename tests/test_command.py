"""A commanded rolling speed (``command_speeds``, ``command_period``, ``direction="both"``):
drawn per episode and on schedule, shown in the observation and the info, tracked by the reward
as a fixed ``target_speed`` is, its progress term scaled by ``COMMAND_SCALE / |command|``, from a
generator stream of its own."""

import gymnasium as gym
import numpy as np
import pytest

import butterfly_gym
from butterfly_gym import COMMAND_SCALE

ID = "ButterflyRoll-v0"


def run(env, seed, steps, action=0.2):
    obs, info = env.reset(seed=seed)
    out = [(obs, 0.0, info)]
    for _ in range(steps):
        obs, reward, terminated, _, info = env.step(np.full(1, action, np.float32))
        out.append((obs, reward, info))
        if terminated:
            break
    return out


@pytest.mark.parametrize("direction", ["forward", "backward"])
def test_a_constant_command_is_a_target_speed_in_the_observation(direction):
    commanded = run(gym.make(ID, command_speeds=(2.5, 2.5), direction=direction, domain_randomization="robot"), 4, 300, 0.03)
    fixed = run(gym.make(ID, target_speed=2.5, direction=direction, domain_randomization="robot"), 4, 300, 0.03)
    sign = 1.0 if direction == "forward" else -1.0
    assert len(commanded) == len(fixed) > 100
    torque_cost = 0.01 * float(np.float32(0.03)) ** 2
    for step, ((o, r, i), (p, s, j)) in enumerate(zip(commanded, fixed)):
        # the same physics and noise bit for bit; one more entry: the command
        assert o[:-1].tobytes() == p.tobytes() and i["laps"] == j["laps"]
        if step > 0:
            # the progress term (the fixed target's reward less its torque cost) times 5 / 2.5
            assert r == pytest.approx(COMMAND_SCALE / 2.5 * (s + torque_cost) - torque_cost, rel=1e-12, abs=1e-15)
        assert o[-1] == np.float32(sign * 2.5 / COMMAND_SCALE) and i["command"] == j["command"] == sign * 2.5


def test_commands_are_drawn_in_range_in_both_directions_and_switch_on_schedule():
    env = gym.make(ID, command_speeds=(1.5, 6.0), command_period=0.5, direction="both")
    assert env.observation_space.shape == (14,)
    signs = set()
    for seed in range(6):
        steps = run(env, seed, 300, action=0.0)
        commands = np.array([i["command"] for _, _, i in steps])
        np.testing.assert_allclose([o[-1] * COMMAND_SCALE for o, _, _ in steps], commands, rtol=1e-6)
        assert np.all((np.abs(commands) >= 1.5) & (np.abs(commands) <= 6.0))
        switches = np.flatnonzero(np.diff(commands)) + 1
        # a new draw every 50 steps of 10 ms, the observation after the step showing it
        assert set(switches) <= {50 * k for k in range(1, 7)} and len(switches) >= min(len(steps) // 50 - 1, 4), switches
        signs |= set(np.sign(commands))
    assert signs == {-1.0, 1.0}


def test_the_vector_env_draws_the_single_envs_commands():
    kwargs = {"command_speeds": (1.5, 6.0), "command_period": 0.3, "direction": "both", "observation_mode": "sensors"}
    venv = gym.make_vec(ID, num_envs=3, **kwargs)
    obs, infos = venv.reset(seed=[5, 6, 7])
    singles = [gym.make(ID, **kwargs) for _ in range(3)]
    for i, env in enumerate(singles):
        o, info = env.reset(seed=5 + i)
        assert obs[i].tobytes() == o.tobytes() and infos["command"][i] == info["command"]
    for _ in range(80):
        obs, _, _, _, infos = venv.step(np.zeros((3, 1), np.float32))
        for i, env in enumerate(singles):
            o, *_, info = env.step(np.zeros(1, np.float32))
            assert obs[i].tobytes() == o.tobytes() and infos["command"][i] == info["command"]


def test_without_a_command_the_info_reports_the_fixed_or_no_target():
    assert gym.make(ID).reset(seed=0)[1]["command"] == 0.0
    assert gym.make(ID, target_speed=3.0, direction="backward").reset(seed=0)[1]["command"] == -3.0


@pytest.mark.parametrize("kwargs, error, name", [
    ({"command_speeds": (2.0, 1.0)}, ValueError, "command_speeds"),
    ({"command_speeds": (0.0, 1.0)}, ValueError, "command_speeds"),
    ({"command_speeds": (1.0, 60.0)}, ValueError, "command_speeds"),
    ({"command_speeds": "fast"}, TypeError, "command_speeds"),
    ({"command_speeds": (1.0, 2.0), "command_period": 0.0}, ValueError, "command_period"),
    ({"command_period": 1.0}, ValueError, "command_period"),
    ({"direction": "both"}, ValueError, "direction"),
    ({"command_speeds": (1.0, 2.0), "target_speed": 2.0}, ValueError, "target_speed"),
])
def test_bad_commands_are_named(kwargs, error, name):
    with pytest.raises(error, match=name):
        gym.make(ID, **kwargs)


def test_scale_is_the_cores():
    assert COMMAND_SCALE == butterfly_gym._native.COMMAND_SCALE == 5.0
