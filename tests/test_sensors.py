"""The sensor observation: what the encoder and the camera of the real robot would read."""

import gymnasium as gym
import numpy as np
import pytest

import butterfly_gym  # noqa: F401
from butterfly_gym import CONTACT_MODES, TASK_DEFAULTS
from butterfly_gym.robot import Robot


def rolled(steps: int = 300, seed: int = 3, amplitude: float = 0.1, **kwargs):
    """Observations and true states (q, qd) of an episode driven by a slow torque wave, until the
    ball first leaves the plate."""
    env = gym.make("ButterflyRoll-v0", observation_mode="sensors", **kwargs)
    obs, info = env.reset(seed=seed)
    observations, states = [obs], [np.concatenate([info["q"], info["qd"]])]
    for k in range(steps):
        obs, _, terminated, _, info = env.step([amplitude * np.sin(0.02 * k)])
        observations.append(obs)
        states.append(np.concatenate([info["q"], info["qd"]]))
        if terminated or CONTACT_MODES[info["mode"]] == "flight":
            break
    return env, np.array(observations, dtype=np.float64), np.array(states)


def test_the_encoder_reads_the_frame_angle_to_its_step():
    env, obs, states = rolled(encoder_resolution=0.002)
    angle = np.arctan2(obs[:, 0], obs[:, 1])
    error = np.angle(np.exp(1j * (angle - states[:, 0])))
    # within half a step, and not exact: the steps are seen
    assert np.abs(error).max() <= 0.001 + 1e-6
    assert np.abs(error).max() > 0.0005


def test_camera_frames_show_the_ball_latency_before_their_arrival():
    """With no noise, each frame's angle is the true inertial ball angle ``varphi - theta`` at
    the frame's arrival (now less its age) less the latency, and its distance is R_c there (the
    true states interpolated between steps by scipy's cubic Hermite spline; to 1e-5 rad and
    1e-6 m)."""
    from scipy.interpolate import CubicHermiteSpline

    latency, period = 0.023, 0.01
    env, obs, states = rolled(camera_latency=latency, camera_noise=0.0)
    times = np.arange(len(obs)) * period
    age = obs[:, 4] * 0.01
    assert (age >= 0).all() and (age < 1.0 / TASK_DEFAULTS["camera_rate"] + 1e-6).all()
    shown = times - age - latency
    late = shown > 0
    assert late.sum() > 50
    inertial = CubicHermiteSpline(times, states[:, 2] - states[:, 0], states[:, 6] - states[:, 4])(shown[late])
    seen = np.arctan2(obs[late, 2].astype(np.float64), obs[late, 3])
    assert np.abs(np.angle(np.exp(1j * (seen - inertial)))).max() < 1e-5
    rc = CubicHermiteSpline(times, states[:, 1], states[:, 5])(shown[late])
    assert np.abs(np.hypot(obs[late, 2], obs[late, 3]) * 0.1 - rc).max() < 1e-6
    # and it is late: the current state would be further off
    now = np.angle(np.exp(1j * (seen - (states[late, 2] - states[late, 0]))))
    assert np.abs(now).max() > 5e-3


def test_camera_noise_has_its_standard_deviation_and_frames_are_held():
    noise = 5e-4
    _, clean, _ = rolled(camera_noise=0.0, seed=5)
    _, noisy, _ = rolled(camera_noise=noise, seed=5)
    residual = (noisy[:, 2:4] - clean[:, 2:4]) * 0.1
    assert residual.std() == pytest.approx(noise, rel=0.1)
    # a camera slower than the control loop repeats its frame, with the frame's age growing
    _, slow, _ = rolled(camera_rate=40.0, seed=5)
    repeated = np.all(slow[1:, 2:4] == slow[:-1, 2:4], axis=1)
    assert repeated.mean() == pytest.approx(1.0 - 40.0 / 100.0, abs=0.05)
    assert (slow[1:, 4][repeated] > slow[:-1, 4][repeated]).all()


def test_the_last_actions_are_observed_newest_first():
    env = gym.make("ButterflyRoll-v0", observation_mode="sensors")
    obs, _ = env.reset(seed=0)
    assert (obs[5:] == 0).all()
    for a in (0.5, -0.25, 2.0):
        obs, *_ = env.step([a])
    np.testing.assert_array_equal(obs[5:], np.array([1.0, -0.25, 0.5], dtype=np.float32))


def test_a_robot_brings_its_camera_and_the_distribution_draws_around_it():
    robot = Robot.preset("ntnu-2021")
    env = gym.make("ButterflyRoll-v0", robot="ntnu-2021", observation_mode="sensors")
    env.reset(seed=0)
    sensors = env.unwrapped.sensors
    assert sensors["camera_latency"] == robot.camera.latency and sensors["camera_rate"] == robot.camera.rate
    assert sensors["camera_noise"] == robot.camera.noise
    assert sensors["encoder_resolution"] == robot.camera.encoder_resolution
    env = gym.make("ButterflyRoll-v0", robot="ntnu-2021", observation_mode="sensors", domain_randomization="robot")
    draws = []
    for seed in range(40):
        env.reset(seed=seed)
        draws.append(env.unwrapped.sensors)
    latency = np.array([d["camera_latency"] for d in draws]) / robot.camera.latency
    rate = np.array([d["camera_rate"] for d in draws]) / robot.camera.rate
    noise = np.array([d["camera_noise"] for d in draws]) / robot.camera.noise
    assert 0.5 <= latency.min() and latency.max() <= 1.5 and latency.std() > 0.15
    assert 0.9 <= rate.min() and rate.max() <= 1.1
    assert 0.5 <= noise.min() and noise.max() <= 15.0
    env.reset(seed=3)
    again = env.unwrapped.sensors
    assert again == draws[3]


def test_the_sensor_episode_is_the_encoded_episode():
    """The camera's draws come from a stream of their own: the same seed gives the same states
    in either observation mode, under the robot distribution too."""
    kwargs = {"domain_randomization": "robot", "robot": "ntnu-2021"}
    _, _, with_sensors = rolled(steps=100, **kwargs)
    assert len(with_sensors) > 50
    env = gym.make("ButterflyRoll-v0", **kwargs)
    _, info = env.reset(seed=3)
    states = [np.concatenate([info["q"], info["qd"]])]
    for k in range(len(with_sensors) - 1):
        *_, info = env.step([0.1 * np.sin(0.02 * k)])
        states.append(np.concatenate([info["q"], info["qd"]]))
    np.testing.assert_array_equal(np.array(states), with_sensors)


def test_vector_env_sensors_match_single_envs():
    kwargs = {"observation_mode": "sensors", "robot": "ntnu-2021", "domain_randomization": "robot"}
    vec = gym.make_vec("ButterflyRoll-v0", 3, vectorization_mode="vector_entry_point", **kwargs)
    obs, _ = vec.reset(seed=10)
    singles = [gym.make("ButterflyRoll-v0", **kwargs) for _ in range(3)]
    first = np.array([e.reset(seed=10 + i)[0] for i, e in enumerate(singles)])
    np.testing.assert_array_equal(obs, first)
    for k in range(50):
        actions = np.full((3, 1), 0.05 * np.cos(0.05 * k), dtype=np.float32)
        obs, _, terminated, _, _ = vec.step(actions)
        single = [e.step(actions[i]) for i, e in enumerate(singles)]
        np.testing.assert_array_equal(obs, np.array([out[0] for out in single]))
        np.testing.assert_array_equal(terminated, [out[2] for out in single])
        if terminated.any():
            break


@pytest.mark.parametrize("name, value", [("camera_rate", 0.0), ("camera_latency", -0.01), ("camera_noise", 1.0),
                                         ("encoder_resolution", 0.5), ("camera_rate", float("nan"))])
def test_bad_sensor_settings_are_named(name, value):
    with pytest.raises(ValueError, match=name):
        gym.make("ButterflyRoll-v0", observation_mode="sensors", **{name: value})


def test_bad_sensor_ranges_are_named():
    with pytest.raises(ValueError, match="camera_latency"):
        gym.make("ButterflyRoll-v0", domain_randomization="robot", robot_ranges={"camera_latency": (2.0, 1.0)})


def test_a_sensor_batch_observes_the_exact_state_as_an_exact_state_batch_does():
    """``Batch.observe_as``: the encoded and raw observations of a sensor batch are those of
    batches in those modes on the same seed and actions (a teacher's view beside the sensors)."""
    from butterfly_gym.envs.config import BatchBuffers, RollConfig

    def buffers(mode):
        batch = RollConfig(observation_mode=mode, latency=1).batch(3, autoreset="next_step")
        b = BatchBuffers(batch, RollConfig(observation_mode=mode).observation_space().dtype)
        for i in range(3):
            b.reset(i, 40 + i, None)
        return batch, b

    sensors, s = buffers("sensors")
    (_, encoded), (_, raw) = buffers("encoded"), buffers("raw")
    rng = np.random.default_rng(0)
    for _ in range(50):
        actions = rng.uniform(-1.0, 1.0, 3)
        for b in (s, encoded, raw):
            b.step(actions)
        assert np.array_equal(sensors.observe_as("encoded"), encoded.obs)
        assert np.array_equal(sensors.observe_as("raw"), raw.obs)
    with pytest.raises(ValueError, match="observation"):
        sensors.observe_as("pixels")
