"""The state estimator on the sensor observation and controllers that act on observations only."""

import gymnasium as gym
import numpy as np
import pytest

import butterfly_gym  # noqa: F401
from butterfly_gym import CONTACT_MODES
from butterfly_gym.controllers import OnObservation, TransverseLQR, VirtualConstraint, decode
from butterfly_gym.estimation import RollingEstimator


def estimate_along(steps: int = 250, seed: int = 2, **settings):
    """The estimator beside an episode the transverse LQR drives from the true state: the
    estimate and the true (theta, varphi, theta', varphi') at each step while rolling, and the
    estimator."""
    env = gym.make("ButterflyRoll-v0", observation_mode="sensors", camera_noise=1e-4)
    estimator = RollingEstimator.for_env(env, **settings)
    controller = TransverseLQR()
    obs, info = env.reset(seed=seed)
    estimator.reset(obs)
    estimates, truth = [], []
    for _ in range(steps):
        obs, _, terminated, _, info = env.step([controller(info["q"], info["qd"])])
        assert not terminated
        estimator.update(obs)
        if CONTACT_MODES[info["mode"]] == "stick":
            estimates.append(estimator.x[:4])
            truth.append([info["q"][0], info["q"][2], info["qd"][0], info["qd"][2]])
    return np.array(estimates)[50:], np.array(truth)[50:], estimator


def test_the_estimate_follows_the_true_state_while_rolling():
    estimate, truth, _ = estimate_along()
    rms = np.sqrt(((estimate - truth) ** 2).mean(axis=0))
    # the encoder's step is 1e-3 rad, the camera's noise 1e-4 m over R_c ~ 0.08 m
    assert rms[0] < 1e-3 and rms[1] < 5e-3
    assert rms[2] < 0.15 and rms[3] < 0.15
    assert np.abs(truth[:, 3]).mean() > 1.0  # and the ball did roll


def test_the_late_camera_is_taken_at_the_time_it_shows():
    """An estimator told the camera's real latency (27 ms) tracks varphi better than one that
    takes the frames as current."""
    estimate, truth, _ = estimate_along()
    naive, naive_truth, _ = estimate_along(camera_latency=0.0)
    right = np.sqrt(((estimate[:, 1] - truth[:, 1]) ** 2).mean())
    wrong = np.sqrt(((naive[:, 1] - naive_truth[:, 1]) ** 2).mean())
    assert right < 0.5 * wrong


def test_the_camera_latency_is_learned_from_the_geometry():
    """Told 15 +- 10 ms where the camera is 27 ms late, the estimator finds the latency within
    1 ms in 2.5 s of rolling and tracks varphi within 1.5 times the error of one told the truth;
    not learned, the same wrong latency costs more than twice the told error."""
    told, truth, _ = estimate_along()
    learned, learned_truth, estimator = estimate_along(camera_latency=0.015, latency_spread=0.01)
    wrong, wrong_truth, _ = estimate_along(camera_latency=0.015)
    assert estimator.camera_latency == pytest.approx(butterfly_gym.TASK_DEFAULTS["camera_latency"], abs=1e-3)
    assert 0.0 < estimator.latency_sd < 1e-3

    def error(estimate, state):
        return np.sqrt(((estimate[:, 1] - state[:, 1]) ** 2).mean())

    assert error(learned, learned_truth) < 1.5 * error(told, truth)
    assert error(wrong, wrong_truth) > 2.0 * error(told, truth)


def test_the_latency_prior_comes_back_at_reset():
    env = gym.make("ButterflyRoll-v0", observation_mode="sensors")
    estimator = RollingEstimator.for_env(env, camera_latency=0.015, latency_spread=0.01)
    obs, _ = env.reset(seed=1)
    estimator.reset(obs)
    estimator.camera_latency = 0.02
    estimator.reset(obs)
    assert estimator.camera_latency == 0.015 and estimator.latency_sd == pytest.approx(0.01)


def test_distribution_settings_are_the_distributions_moments():
    from butterfly_gym.estimation import distribution_settings

    env = gym.make("ButterflyRoll-v0", observation_mode="sensors", camera_latency=0.02, camera_noise=1e-5)
    ranges = {"camera_latency": (0.5, 1.5), "camera_noise": (1.0, 3.0)}
    settings = distribution_settings(env, ranges)
    draws = np.random.default_rng(0).uniform(1.0, 3.0, 200_000)
    assert settings["camera_latency"] == pytest.approx(0.02)
    assert settings["latency_spread"] == pytest.approx(0.02 * np.std(np.random.default_rng(1).uniform(0.5, 1.5, 200_000)), rel=1e-2)
    assert settings["camera_noise"] == pytest.approx(1e-5 * np.sqrt((draws**2).mean()), rel=1e-2)


def test_controllers_on_observations_read_no_true_state():
    """On the raw observation without delay the observation is the state: the controller's
    action is the one it takes on the true state; on the encoded one, the decoded state is the
    state to float32 precision."""
    for mode in ("raw", "encoded"):
        env = gym.make("ButterflyRoll-v0", observation_mode=mode)
        on_obs = OnObservation.for_env(env, VirtualConstraint())
        reference = VirtualConstraint()
        obs, info = env.reset(seed=4)
        on_obs.reset(obs)
        reference.reset()
        for _ in range(100):
            action = on_obs(obs)
            expected = reference(info["q"], info["qd"])
            assert action == pytest.approx(expected, abs=1e-9 if mode == "raw" else 1e-4)
            obs, _, terminated, _, info = env.step([action])
            assert not terminated
    q, qd = decode(obs)
    assert np.angle(np.exp(1j * (q[2] - q[0] - (info["q"][2] - info["q"][0])))) == pytest.approx(0.0, abs=1e-6)
    np.testing.assert_allclose(qd, info["qd"], rtol=1e-5, atol=1e-5)


def test_the_transverse_lqr_rolls_on_the_sensors_alone():
    env = gym.make("ButterflyRoll-v0", observation_mode="sensors", max_episode_steps=700)
    controller = OnObservation.for_env(env, TransverseLQR())
    obs, _ = env.reset(seed=7)
    controller.reset(obs)
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step([controller(obs)])
    assert not terminated and info["laps"] > 1.5


def test_the_estimator_of_the_episode_models_its_draw():
    """``episode=True`` models the robot the episode drew (its ball and outline), the default
    the env's nominal robot."""
    env = gym.make("ButterflyRoll-v0", observation_mode="sensors", domain_randomization="robot")
    env.reset(seed=3)
    drawn = env.unwrapped.simulator()
    own = RollingEstimator.for_env(env, episode=True).sim
    nominal = RollingEstimator.for_env(env).sim
    assert own.params.ball_mass == drawn.params.ball_mass != nominal.params.ball_mass
    angles = np.linspace(0.0, 2.0 * np.pi, 64)
    radii = [[plate.radius(a) for a in angles] for plate in (own.plate, drawn.plate, nominal.plate)]
    np.testing.assert_array_equal(radii[0], radii[1])
    assert np.abs(np.subtract(radii[0], radii[2])).max() > 1e-5
    with pytest.raises(TypeError, match="episode=True"):
        RollingEstimator.for_env(env.unwrapped.config, episode=True)


def test_bad_use_is_named():
    env = gym.make("ButterflyRoll-v0")
    with pytest.raises(ValueError, match="observation_mode='sensors'"):
        RollingEstimator.for_env(env)
    estimator = RollingEstimator()
    with pytest.raises(RuntimeError, match="reset"):
        estimator.update(np.zeros(8))
    with pytest.raises(ValueError, match="shape"):
        estimator.reset(np.zeros(13))
    with pytest.raises(ValueError, match="camera_latency"):
        RollingEstimator(camera_latency=-1.0)
    with pytest.raises(ValueError, match="process_noise"):
        RollingEstimator(process_noise=(1.0, 0.0))
    with pytest.raises(ValueError, match="latency_spread"):
        RollingEstimator(latency_spread=0.0)
    with pytest.raises(ValueError, match="estimator"):
        OnObservation(VirtualConstraint(), "sensors")
