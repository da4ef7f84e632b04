"""ButterflyRoll-v0: Gymnasium and SB3 contracts, task semantics, determinism, bad input."""

import copy
import json
import math
import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings
from hypothesis import strategies as st

import butterfly_gym  # noqa: F401  (registers the env)
from butterfly_gym import CONTACT_MODES
from butterfly_gym.envs import ButterflyRollEnv

ENV_ID = "ButterflyRoll-v0"


def make(**kwargs):
    return gym.make(ENV_ID, **kwargs)


@pytest.mark.parametrize("mode", ["encoded", "raw"])
def test_gymnasium_checker_passes_without_warnings(mode):
    env = make(observation_mode=mode, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


def test_sb3_checker_passes_without_warnings():
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(make(), warn=True)


def test_make_works_without_importing_the_package():
    code = "import gymnasium as gym; e = gym.make('butterfly_gym:ButterflyRoll-v0'); print(e.reset(seed=0)[0].shape)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "(13,)"


def test_spaces_time_limit_and_render_fps():
    env = make()
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    assert env.observation_space.shape == (13,) and env.observation_space.dtype == np.float32
    assert env.spec.max_episode_steps == 2000
    assert make(control_period=0.02).unwrapped.metadata["render_fps"] == 50
    raw = make(observation_mode="raw")
    assert raw.observation_space.shape == (8,) and raw.observation_space.dtype == np.float64


def rollout(env, seed, steps=300, action_seed=0):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(action_seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(rng.uniform(-0.3, 0.3, size=1).astype(np.float32))
        out.append(np.append(obs, reward))
        if terminated or truncated:
            obs, _ = env.reset()
            out.append(obs)
    return out


ROLLOUT_DIGEST = """
import hashlib, sys
import gymnasium as gym
import numpy as np
sys.path.insert(0, {tests!r})
from test_env import rollout
env = gym.make("butterfly_gym:ButterflyRoll-v0", domain_randomization=True, observation_noise=1.0)
print(hashlib.sha256(b"".join(x.tobytes() for x in rollout(env, 7))).hexdigest())
"""


def test_same_seed_same_trajectory_bit_for_bit_and_seeds_differ():
    a, b = rollout(make(), 7), rollout(make(), 7)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    c = rollout(make(), 8)
    assert not np.array_equal(a[0], c[0])


def test_same_seed_same_trajectory_across_processes():
    import hashlib
    import os

    env = make(domain_randomization=True, observation_noise=1.0)
    here = hashlib.sha256(b"".join(x.tobytes() for x in rollout(env, 7))).hexdigest()
    code = ROLLOUT_DIGEST.format(tests=os.path.dirname(__file__))
    digests = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
               for _ in range(2)]
    assert digests == [here, here]


def test_reset_starts_rolling_near_the_waist_and_accepts_an_exact_state():
    env = make(observation_mode="raw")
    obs, info = env.reset(seed=0)
    assert CONTACT_MODES[info["mode"]] == "stick" and abs(obs[2]) <= 0.05 and abs(obs[0]) <= 0.05
    sim = env.unwrapped.simulator()
    q, qd = sim.rest_state(0.1, 0.2)
    obs, info = env.reset(options={"state": (q, qd)})
    # the start is projected onto the contact manifold: equal to round-off
    np.testing.assert_allclose(obs[:4], q, rtol=0, atol=1e-15)
    assert not obs[4:].any() and info["laps"] == 0.0


def test_reward_is_progress_minus_torque_cost():
    env = make(observation_mode="raw", reset_rate=0.0)
    obs, _ = env.reset(seed=3)
    for a in (0.2, -0.5, 0.0, 1.7):
        before = obs[2]
        obs, reward, terminated, _, info = env.step(np.array([a], dtype=np.float32))
        clipped = min(a, 1.0)
        assert info["torque"] == pytest.approx(0.1 * clipped, abs=1e-7)
        assert reward == pytest.approx(10.0 * (obs[2] - before) - 0.01 * clipped**2, abs=1e-9)


def test_backward_direction_and_target_speed_change_the_progress_term():
    fwd, back = make(observation_mode="raw"), make(observation_mode="raw", direction="backward")
    for env in (fwd, back):
        env.reset(seed=4)
    (o1, r1, *_), (o2, r2, *_) = fwd.step(np.zeros(1)), back.step(np.zeros(1))
    np.testing.assert_array_equal(o1, o2)
    assert r1 == pytest.approx(-r2)
    track = make(observation_mode="raw", target_speed=2.0, torque_cost=0.0)
    obs, _ = track.reset(seed=4)
    new, reward, *_ = track.step(np.zeros(1))
    progress = new[2] - obs[2]
    assert reward == pytest.approx(10.0 * (0.02 - abs(progress - 0.02)), abs=1e-12)


def test_dropping_the_ball_terminates_with_the_penalty():
    env = make(observation_mode="raw")
    env.reset(seed=0)
    for _ in range(500):
        _, reward, terminated, truncated, info = env.step(np.ones(1))
        if terminated:
            break
    assert terminated and not truncated
    assert CONTACT_MODES[info["mode"]] == "flight" and info["gap"] > 0.02
    assert reward < -9.0


def test_time_limit_truncates():
    env = make(max_episode_steps=5, torque_cost=0.0)
    env.reset(seed=0)
    ends = [env.step(np.zeros(1))[3] for _ in range(5)]
    assert ends == [False] * 4 + [True]


@settings(max_examples=60, deadline=None)
@given(action=st.one_of(
    st.floats(), st.integers(-10, 10), st.text(max_size=3), st.none(),
    st.lists(st.floats(), max_size=3),
    st.builds(lambda x, dt: np.asarray(x).astype(dt), st.lists(st.floats(-1e3, 1e3), min_size=0, max_size=3),
              st.sampled_from(["float16", "float32", "float64", "int8", "int64", "bool", "complex64", "object"])),
))
def test_any_action_steps_or_raises_a_type_or_value_error(action):
    env = make()
    env.reset(seed=0)
    try:
        obs, reward, *_ = env.step(action)
    except (TypeError, ValueError):
        return
    assert np.isfinite(obs).all() and math.isfinite(reward)


@pytest.mark.parametrize("action", [0.5, [0.5], [[0.5]], np.float16(0.5), np.array([[0.5]], dtype=np.float32), (0.5,)])
def test_every_form_of_one_action_steps_as_its_float64_array(action):
    env, reference = make(), make()
    env.reset(seed=3)
    reference.reset(seed=3)
    assert np.array_equal(env.step(action)[0], reference.step(np.array([0.5]))[0])


@pytest.mark.parametrize(("action", "clipped"), [(3, 1.0), (np.array([-2.5]), -1.0), ([[7.0]], 1.0)])
def test_actions_beyond_the_range_are_clipped(action, clipped):
    env, reference = make(), make()
    env.reset(seed=4)
    reference.reset(seed=4)
    assert np.array_equal(env.step(action)[0], reference.step(np.array([clipped]))[0])


@pytest.mark.parametrize(
    ("action", "error"),
    [(np.array([np.nan]), ValueError), (np.array([np.inf]), ValueError), (np.zeros(2), ValueError),
     (np.zeros((1, 2)), ValueError), ("push", TypeError)],
)
def test_bad_actions_raise(action, error):
    env = make()
    env.reset(seed=0)
    with pytest.raises(error, match="action"):
        env.unwrapped.step(action)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"direction": "left"}, "direction"),
        ({"observation_mode": "pixels"}, "observation_mode"),
        ({"latency": -1}, "latency"),
        ({"latency": 2.5}, "latency"),
        ({"max_torque": 0.0}, "max_torque"),
        ({"control_period": -0.01}, "control_period"),
        ({"target_speed": -1.0}, "target_speed"),
        ({"observation_noise": math.nan}, "observation_noise"),
        ({"domain_randomization": {"ball_mass": (1.2, 0.8)}}, "ball_mass"),
        ({"domain_randomization": {"colour": (0.0, 1.0)}}, "colour"),
        ({"render_mode": "ascii"}, "render_mode"),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ButterflyRollEnv(**kwargs)


def test_task_settings_come_from_the_core_schema():
    """The env's real-valued settings and their defaults are the core's, and the core refuses a
    value outside each one's range with a message naming it."""
    import dataclasses

    from butterfly_gym._native import TASK_DEFAULTS
    from butterfly_gym.envs.config import RollConfig

    fields = {f.name for f in dataclasses.fields(RollConfig)}
    assert set(TASK_DEFAULTS) <= fields
    config = RollConfig()
    assert {name: getattr(config, name) for name in TASK_DEFAULTS} == TASK_DEFAULTS
    assert set(TASK_DEFAULTS) >= {"control_period", "slip_cost", "flight_cost", "observation_noise"}
    for name in TASK_DEFAULTS:
        with pytest.raises(ValueError, match=name):
            RollConfig(**{name: -1.0}).batch(1)


def test_bad_reset_options_raise():
    env = make()
    with pytest.raises(ValueError, match="state"):
        env.reset(options={"state": ([0.0, 0.08, 0.0], [0.0] * 4)})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"stat": None})
    with pytest.raises(ValueError, match="penetrates"):
        env.reset(options={"state": ([0.0, 0.05, 0.0, 0.0], [0.0] * 4)})


def test_domain_randomization_draws_seeded_parameters_per_episode():
    env = make(domain_randomization=True)
    env.reset(seed=1)
    first = env.unwrapped.simulator().params
    env.reset()
    second = env.unwrapped.simulator().params
    assert first != second
    assert 0.6 * 0.5 <= first.friction_static / 0.5 <= 1.4
    again = make(domain_randomization=True)
    again.reset(seed=1)
    assert again.unwrapped.simulator().params == first
    fixed = make(domain_randomization={"frame_inertia": (2.0, 2.0)})
    fixed.reset(seed=0)
    assert fixed.unwrapped.simulator().params.frame_inertia == pytest.approx(2 * 1.581e-3)


def test_observation_noise_is_seeded_and_latency_delays_the_observation():
    clean, noisy = make(observation_mode="raw"), make(observation_mode="raw", observation_noise=1.0)
    a, _ = clean.reset(seed=2)
    b, _ = noisy.reset(seed=2)
    assert not np.array_equal(a, b) and np.allclose(a, b, atol=0.5)
    c, _ = make(observation_mode="raw", observation_noise=1.0).reset(seed=2)
    np.testing.assert_array_equal(b, c)
    delayed = make(observation_mode="raw", latency=3)
    delayed.reset(seed=2)
    history = [a]
    for _ in range(6):
        history.append(clean.step(np.full(1, 0.1))[0])
        obs, _, _, _, info = delayed.step(np.full(1, 0.1))
        np.testing.assert_array_equal(obs, history[max(len(history) - 4, 0)])
    np.testing.assert_array_equal(info["q"], history[-1][:4])


def test_deepcopy_and_pickle_continue_bit_identically_through_resets():
    # noise, latency and randomization put state in the generators and the observation history
    env = gym.make(ENV_ID, observation_noise=1.0, latency=2, domain_randomization=True)
    env.reset(seed=5)
    actions = np.random.default_rng(0).uniform(-1, 1, (400, 1)).astype(np.float32)
    for a in actions[:20]:
        env.step(a)
    for kind in ("deepcopy", "pickle"):
        original = copy.deepcopy(env)
        twin = copy.deepcopy(env) if kind == "deepcopy" else pickle.loads(pickle.dumps(env))
        resets = 0
        for a in actions[20:]:
            x, y = original.step(a), twin.step(a)
            assert x[0].tobytes() == y[0].tobytes() and x[1:4] == y[1:4], kind
            assert x[4]["q"].tobytes() == y[4]["q"].tobytes() and x[4]["mode"] == y[4]["mode"], kind
            if x[2] or x[3]:
                resets += 1
                assert original.reset()[0].tobytes() == twin.reset()[0].tobytes(), kind
        assert resets > 0, "the random actions drop the ball"


def test_rendered_frames_change_as_the_ball_moves():
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (480, 480, 3) and first.dtype == np.uint8
    for _ in range(30):
        env.step(np.full(1, 0.1))
    second = env.render()
    changed = np.any(first != second, axis=2).mean()
    assert 0.001 < changed < 0.5, f"{changed:.4f} of the pixels changed"


def test_record_video_writes_a_file(tmp_path):
    folder = tmp_path / "videos"
    env = gym.wrappers.RecordVideo(make(render_mode="rgb_array", max_episode_steps=20), str(folder), disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(1))
        done = terminated or truncated
    env.close()
    assert list(folder.glob("*.mp4"))


def test_human_rendering_opens_a_window(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    env = make(render_mode="human", control_period=0.001)
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.zeros(1))
    assert env.unwrapped._window is not None
    env.close()
    assert env.unwrapped._window is None


def test_bench_command_prints_tables_and_writes_json(tmp_path, capsys):
    from bench.__main__ import main

    results = main(["--seconds", "0.05", "--sections", "single,vector", "--json", str(tmp_path / "b.json")])
    assert set(results) == set(json.loads((tmp_path / "b.json").read_text()))
    assert set(results["single"]) == {"ButterflyRoll-v0", "CartPole-v1", "Pendulum-v1", "InvertedPendulum-v5"}
    # a ratio against a peer in the same run: on one thread the native batch of 256 outsteps
    # Gymnasium's SyncVectorEnv over 256 single envs (7x on the machine of docs/benchmarks.md)
    vector = results["vector"]
    assert vector["ButterflyRoll-v0 make_vec N=256 (1 thread)"] > 2 * vector["ButterflyRoll-v0 SyncVectorEnv N=256"], vector
    out = capsys.readouterr().out
    assert "| 256 |" in out and "| single env >= CartPole-v1 |" in out and "make_vec, 1 thread |" in out
    assert "ButterflyRoll-v0 make_vec N=256 (1 thread)" in results["vector"]


def test_bench_step_section_times_the_three_regimes_and_checks_its_arguments(tmp_path, capsys):
    from bench import step
    from bench.__main__ import main
    from butterfly_gym._native import control_step_seconds

    results = main(["--sections", "step", "--json", str(tmp_path / "b.json")])
    assert set(results["step"]) == {"rolling in the waist", "replay of recorded policy torques",
                                    "uniform random torques with restarts"}
    # microseconds per 10 ms step, in Rust: above a nanosecond, below a millisecond
    assert all(1e-3 < us < 1e3 for us in results["step"].values())
    out = capsys.readouterr().out
    assert "| rolling in the waist |" in out and "| goal |" not in out, "the physics' absolute speed is reported, not judged"
    runs = step.recorded_runs()
    assert [len(torques) for _, _, torques in runs] == [150, 150, 150] and all(len(q) == len(qd) == 4 for q, qd, _ in runs)
    bad = [(("rolling", 0), "steps = 0"), (("walking", 10), "regime"), (("replay", 10), "without runs"),
           (("random", 10, runs), "with runs"), (("replay", 10, [([0.0] * 3, [0.0] * 4, [0.0])]), "q must have shape"),
           (("replay", 10, [(runs[0][0], runs[0][1], [])]), "at least one torque"),
           (("replay", 10, [([0.0] * 4, [0.0] * 4, [0.0])]), "R_c"), (("rolling", 10, None, 1.0), "tolerance")]
    for args, message in bad:
        with pytest.raises(ValueError, match=message):
            control_step_seconds(*args)


def test_bench_physics_judges_both_engines_against_the_independent_references():
    from bench import physics
    from butterfly_gym.mujoco_peer import BUILDS

    circle, rolling, rest, impact = physics.circle(), physics.rolling(), physics.rest(), physics.impact()
    frictionless = circle["frictionless"]
    assert abs(circle["analytic, frictionless"] - np.arccos(2.0 * np.cos(physics.CIRCLE_START) / 3.0)) < 1e-15
    assert abs(frictionless["ours"]["angle"] - circle["analytic, frictionless"]) < 1e-8
    assert frictionless["ours"]["contact_losses"] == 1 and circle["friction 1"]["ours"]["contact_losses"] == 1
    assert rolling["ours"]["energy_drift"] < 1e-6 and rolling["ours"]["penetration"] < 1e-12
    assert rest["ours"]["creep"] < 1e-12 and rest["ours"]["penetration"] < 1e-12
    assert impact["ours"]["impacts"] >= 1 and impact["ours"]["penetration"] < 1e-12
    assert set(frictionless["mujoco"]) == {b.label for b in BUILDS}
    for b in BUILDS:
        # MuJoCo's soft contact: it separates at least 1 mrad from the analytic angle, the ball
        # sinks in by more than 1 um, rolling loses energy
        assert abs(frictionless["mujoco"][b.label]["angle"] - circle["analytic, frictionless"]) > 1e-3
        assert frictionless["mujoco"][b.label]["contact_losses"] >= 1
        assert rolling["mujoco"][b.label]["penetration"] > 1e-6 and rest["mujoco"][b.label]["creep"] > 1e-6
        assert rolling["mujoco"][b.label]["energy_drift"] > 1e-3 and impact["mujoco"][b.label]["penetration"] > 1e-6
    assert rolling["speed"]["ours"] > 0 and set(impact["speed"]) == {"ours", *(b.label for b in BUILDS)}


def test_bench_ppo_section_trains_on_both_envs():
    from bench import ppo

    rates = ppo.table(rollouts=1, repeats=1)
    assert set(rates) == {"ButterflyVecEnv", "zero-cost VecEnv"}
    # the same PPO with physics behind it is not faster than with none (noise allowed for)
    assert 0 < rates["ButterflyVecEnv"] < 1.5 * rates["zero-cost VecEnv"], rates


def test_bench_ppo_time_split_adds_up_and_busy_envs_take_their_time():
    from bench import ppo

    settings = {"n_steps": 16, "batch_size": 16, "n_epochs": 1}
    spinning = ppo.time_split(ppo.busy_env(2, ppo.spin(500.0)), 64, settings, 0.99)
    assert set(spinning) == {"total", "step_wait", "wrappers", "forward", "train"}
    assert all(t >= 0 for t in spinning.values()) and sum(spinning.values()) - spinning["total"] < spinning["total"]
    assert 500 <= spinning["step_wait"] < spinning["total"]
    sorting = ppo.time_split(ppo.busy_env(2, ppo.sweep_memory(64)), 64, settings, 0.99)
    assert sorting["step_wait"] > 0 and sorting["forward"] > 0 and sorting["train"] > 0


def test_sim_error_is_reported_by_every_env():
    env = make()
    _, info = env.reset(seed=0)
    assert isinstance(info["sim_error"], np.bool_) and not info["sim_error"]
    _, _, _, _, info = env.step(np.zeros(1, dtype=np.float32))
    assert isinstance(info["sim_error"], np.bool_) and not info["sim_error"]
    venv = gym.make_vec(ENV_ID, num_envs=2)
    venv.reset(seed=0)
    infos = venv.step(np.zeros((2, 1), dtype=np.float32))[4]
    assert infos["sim_error"].dtype == bool and not infos["sim_error"].any()
