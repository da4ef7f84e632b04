"""Robot files and presets: saved and loaded as they were, taken by the envs, bad ones refused."""

import json

import gymnasium as gym
import numpy as np
import pytest

import butterfly_gym  # noqa: F401  (registers the env)
from butterfly_gym import Params, plates
from butterfly_gym.robot import PRESETS, Camera, Robot, as_robot


def test_a_robot_file_round_trips(tmp_path):
    robot = Robot(params=Params(frame_inertia=8.8e-4, rolling_resistance=4e-5, frame_torque_bias=6e-4),
                  plate_cos=(0.114, 0.0, -0.04), camera=Camera(latency=0.01, tilt=-0.02, noise=1e-5, rate=156.0),
                  uncertainty={"frame_inertia": 3e-6}, logs=("a", "b"))
    path = tmp_path / "robot.json"
    robot.save(path)
    assert Robot.load(path) == robot
    assert as_robot(str(path)) == robot and as_robot(path) == robot


@pytest.mark.parametrize("name", PRESETS)
def test_each_preset_loads_and_makes_an_env_with_its_physics(name):
    robot = Robot.preset(name)
    env = gym.make("ButterflyRoll-v0", robot=name)
    assert env.unwrapped.config.params == robot.params
    assert repr(env.unwrapped.config.plate) == repr(robot.plate())
    obs, _ = env.reset(seed=0)
    for _ in range(20):
        obs, *_ = env.step(np.zeros(1, dtype=np.float32))
    assert np.isfinite(obs).all()


def test_the_calibrated_preset_differs_from_the_default_robot_where_the_logs_said():
    robot = Robot.preset("ntnu-2021")
    # the frame about half as heavy as published, direction-dependent bearing friction, rolling resistance
    assert 0.4 < robot.params.frame_inertia / Params().frame_inertia < 0.7
    assert robot.params.frame_torque_bias > 0.0 and robot.params.rolling_resistance > 0.0
    assert all(name in robot.uncertainty for name in ("frame_inertia", "frame_coulomb", "ball_inertia", "latency"))


def test_bad_robots_are_refused_with_the_argument_named(tmp_path):
    with pytest.raises(ValueError, match="neither a preset"):
        as_robot("no-such-robot")
    with pytest.raises(TypeError, match="robot must be"):
        as_robot(3.0)
    with pytest.raises(ValueError, match="robot preset"):
        Robot.preset("nope")
    with pytest.raises(ValueError, match="not both"):
        gym.make("ButterflyRoll-v0", robot="ntnu-2021", params=Params(frame_inertia=1e-3))
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"camera": {"latency": "late"}}))
    with pytest.raises(ValueError, match="latency"):
        Robot.load(bad)
    bad.write_text(json.dumps({"params": {"frame_inertia": -1.0}}))
    with pytest.raises(ValueError, match="frame_inertia"):
        Robot.load(bad)
    bad.write_text(json.dumps({"plates": {}}))
    with pytest.raises(ValueError, match="unknown keys"):
        Robot.load(bad)


def test_a_robot_on_the_default_plate_is_the_default_env():
    robot = Robot(plate_cos=(plates.BUTTERFLY_A, 0.0, -plates.BUTTERFLY_B))
    a = gym.make("ButterflyRoll-v0", robot=robot, observation_mode="raw")
    b = gym.make("ButterflyRoll-v0", plate=plates.Fourier([plates.BUTTERFLY_A, 0.0, -plates.BUTTERFLY_B]), observation_mode="raw")
    oa, _ = a.reset(seed=4)
    ob, _ = b.reset(seed=4)
    for _ in range(50):
        oa, *_ = a.step(np.full(1, 0.2, dtype=np.float32))
        ob, *_ = b.step(np.full(1, 0.2, dtype=np.float32))
    assert np.array_equal(oa, ob)


def test_a_robot_in_the_vector_env_is_the_same_robot():
    robot = Robot.preset("ntnu-2021")
    vector = gym.make_vec("ButterflyRoll-v0", num_envs=3, robot="ntnu-2021")
    assert vector.unwrapped.config.params == robot.params


def test_the_robot_distribution_is_recentred_on_the_calibrated_robot():
    from butterfly_gym.randomization import CALIBRATED_SPREAD

    robot = Robot.preset("ntnu-2021")
    env = gym.make("ButterflyRoll-v0", robot="ntnu-2021", domain_randomization="robot")
    inertias, latencies = [], set()
    for seed in range(40):
        env.reset(seed=seed)
        p = env.unwrapped.simulator().params
        inertias.append(p.frame_inertia / robot.params.frame_inertia)
        lo, hi = CALIBRATED_SPREAD["frame_coulomb"]
        assert lo <= p.frame_coulomb / robot.params.frame_coulomb <= hi
        lo, hi = CALIBRATED_SPREAD["ball_mass"]
        assert lo <= p.ball_mass / robot.params.ball_mass <= hi
        assert p.rolling_resistance == robot.params.rolling_resistance
        assert p.frame_torque_bias == robot.params.frame_torque_bias
        latencies.add(env.unwrapped._batch.latency(0))
    lo, hi = CALIBRATED_SPREAD["frame_inertia"]
    assert lo <= min(inertias) and max(inertias) <= hi and max(inertias) - min(inertias) > 0.5 * (hi - lo)
    assert latencies <= set(range(CALIBRATED_SPREAD["latency"][1] + 1)) and len(latencies) > 1
