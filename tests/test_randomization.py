"""The robot distribution (domain_randomization="robot"): every draw inside its documented
ranges and valid for the ball, a deterministic function of the env's seed, and overridable."""

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

import butterfly_gym  # noqa: F401
from butterfly_gym import Simulator, plates
from butterfly_gym.randomization import ROBOT_RANGES
from butterfly_gym.sb3 import ButterflyVecEnv

ENV_ID = "ButterflyRoll-v0"
NOMINAL_MASS, NOMINAL_INERTIA = 3.0e-3, 2.0 / 3.0 * 3.0e-3 * 16.55e-3**2


def draw(env, seed):
    """Parameters, plate, torque limit, latency and noise of the episode after reset(seed)."""
    env.reset(seed=seed)
    batch = env.unwrapped._batch
    sim = env.unwrapped.simulator()
    return sim.params, sim.plate, batch.max_torque(0), batch.latency(0), batch.observation_noise(0)


def outline_deviation(plate):
    """Largest radius difference [m] to the nearer of the two base plates, over 720 angles."""
    phi = np.linspace(0.0, 2.0 * np.pi, 720, endpoint=False)
    r = np.array([plate.radius(p) for p in phi])
    return min(np.abs(r - np.array([base.radius(p) for p in phi])).max() for base in (plates.Butterfly(), plates.Measured()))


def inside(value, bounds):
    lo, hi = bounds
    return lo <= value <= hi


def test_every_draw_is_within_its_documented_range_and_valid_for_the_ball():
    env = gym.make(ENV_ID, domain_randomization="robot")
    latencies, deviations = set(), []
    for seed in range(60):
        p, plate, max_torque, latency, noise = draw(env, seed)
        assert inside(p.frame_inertia, ROBOT_RANGES["frame_inertia"])
        assert inside(p.friction_static, ROBOT_RANGES["friction_static"])
        assert inside(p.friction_kinetic, ROBOT_RANGES["friction_kinetic"]) and p.friction_kinetic <= p.friction_static
        assert inside(p.restitution, ROBOT_RANGES["restitution"])
        assert inside(p.frame_coulomb, ROBOT_RANGES["frame_coulomb"])
        assert inside(p.ball_mass / NOMINAL_MASS, ROBOT_RANGES["ball_mass"])
        assert p.ball_inertia / NOMINAL_INERTIA == pytest.approx(p.ball_mass / NOMINAL_MASS, rel=1e-12)
        assert inside(max_torque / 0.1, ROBOT_RANGES["max_torque"])
        assert inside(noise, ROBOT_RANGES["observation_noise"])
        assert latency in (0, 1, 2)
        latencies.add(latency)
        deviation = outline_deviation(plate)
        assert deviation <= ROBOT_RANGES["outline_deviation"] * 1.001, deviation
        deviations.append(deviation)
        # valid for the ball: a simulator takes the plate, and a rolling start on it holds
        Simulator(p, plate).step(0.0, 0.01)
    assert latencies == {0, 1, 2}
    assert max(deviations) > 0.5 * ROBOT_RANGES["outline_deviation"] and min(deviations) < 1e-4


def test_draws_are_a_function_of_the_seed():
    a, b = gym.make(ENV_ID, domain_randomization="robot"), gym.make(ENV_ID, domain_randomization="robot")
    first = draw(a, 3)
    assert repr(draw(b, 3)) == repr(first)
    assert repr(draw(a, 4)) != repr(first)
    # an episode continues bit for bit through copies, and sub-env i of a vector env seeded s is
    # the single env seeded s + i
    twin = copy.deepcopy(a)

    def run(env):
        out = []
        for _ in range(50):
            obs, _, terminated, _, _ = env.step(np.full(1, 0.3, np.float32))
            out.append(obs)
            if terminated:
                break
        return out

    np.testing.assert_array_equal(run(a), run(twin))
    venv = ButterflyVecEnv(3, domain_randomization="robot")
    venv.seed(10)
    obs = venv.reset()
    for i in range(3):
        single, _ = gym.make(ENV_ID, domain_randomization="robot").reset(seed=10 + i)
        np.testing.assert_array_equal(obs[i], single)
    restored = pickle.loads(pickle.dumps(a))
    assert repr(restored.unwrapped.simulator().plate) == repr(a.unwrapped.simulator().plate)


def test_ranges_can_be_narrowed_and_bad_ones_are_named():
    env = gym.make(ENV_ID, domain_randomization="robot",
                   robot_ranges={"frame_inertia": (8.8e-4, 8.8e-4), "latency": (1, 1), "plates": [plates.Measured()],
                                 "outline_deviation": 0.0})
    p, plate, _, latency, _ = draw(env, 0)
    assert p.frame_inertia == 8.8e-4 and latency == 1 and repr(plate) == repr(plates.Measured())
    for ranges, name in [({"frame_inertia": (2e-3, 1e-3)}, "frame_inertia"), ({"restitution": (0.0, 1.5)}, "restitution"),
                         ({"latency": (3, 1)}, "latency"), ({"outline_deviation": 0.1}, "outline_deviation")]:
        with pytest.raises(ValueError, match=name):
            gym.make(ENV_ID, domain_randomization="robot", robot_ranges=ranges)
    with pytest.raises(ValueError, match="has no entry"):
        gym.make(ENV_ID, domain_randomization="robot", robot_ranges={"colour": (0, 1)})
    with pytest.raises(ValueError, match="robot_ranges: needs"):
        gym.make(ENV_ID, robot_ranges={"frame_inertia": (1e-3, 1e-3)})
    with pytest.raises(ValueError, match="domain_randomization"):
        gym.make(ENV_ID, domain_randomization="robots")


def test_the_default_env_stays_nominal():
    p, plate, max_torque, latency, noise = draw(gym.make(ENV_ID), 0)
    assert p == butterfly_gym.Params() and repr(plate) == repr(plates.Butterfly())
    assert (max_torque, latency, noise) == (0.1, 0, 0.0)


def test_scale_narrows_the_distribution_to_the_nominal_robot():
    nominal = gym.make(ENV_ID, domain_randomization="robot", robot_ranges={"scale": 0.0})
    p, plate, max_torque, latency, noise = draw(nominal, 7)
    assert p == butterfly_gym.Params() and repr(plate) == repr(plates.Butterfly())
    assert (max_torque, latency, noise) == (0.1, 0, 0.0)
    half = gym.make(ENV_ID, domain_randomization="robot", robot_ranges={"scale": 0.5})
    for seed in range(30):
        p, _, _, latency, noise = draw(half, seed)
        lo, hi = ROBOT_RANGES["frame_inertia"]
        assert 1.581e-3 + 0.5 * (lo - 1.581e-3) <= p.frame_inertia <= 1.581e-3 + 0.5 * (hi - 1.581e-3)
        assert latency <= 1 and noise <= 1.0
    venv = ButterflyVecEnv(2, domain_randomization="robot")
    venv.set_robot_scale(0.0)
    venv.seed(0)
    venv.reset()
    assert venv.robot_scale == 0.0 and venv.env_method("simulator", indices=[1])[0].params == butterfly_gym.Params()
    with pytest.raises(ValueError, match="scale"):
        venv.set_robot_scale(1.5)
    with pytest.raises(ValueError, match="robot"):
        ButterflyVecEnv(1).set_robot_scale(0.5)
