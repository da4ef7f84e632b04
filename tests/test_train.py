"""Smoke test of the training and evaluation scripts: a few thousand steps, save, load, evaluate."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "train"))

import evaluate  # noqa: E402
import ppo  # noqa: E402
import sweep  # noqa: E402


@pytest.mark.slow
def test_train_save_load_and_evaluate(tmp_path):
    config = ppo.load_config(ppo.DEFAULT_CONFIG)
    config.update(total_timesteps=4096, checkpoint_every_steps=2048)
    config["env"].update(num_envs=4, max_episode_steps=200)
    config["ppo"].update(n_steps=256, batch_size=256, n_epochs=2)
    config["eval"].update(every_steps=2048, episodes=2)
    out = tmp_path / "run"
    ppo.train(config, out, progress_bar=False)
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "summary.json", "eval/evaluations.npz"):
        assert (out / name).exists(), name
    assert list((out / "checkpoints").glob("*.zip")) and list((out / "tb").iterdir())
    row = evaluate.evaluate("ppo", 2, tmp_path / "eval", policy=out, env_kwargs={"max_episode_steps": 100})
    # success needs 3 laps: 19 rad/s over 1 s episodes, beyond any policy under the torque limit
    assert row["episodes"] == 2 and row["success"] == 0.0 and abs(row["laps"]) < 1.0
    for name in ("results.json", "trajectory.png", "phase.png", "gait.png", "learning_curve.png", "episode.gif"):
        assert (tmp_path / "eval" / name).exists(), name


@pytest.mark.parametrize("agent", ["classical", "zero", "random"])
def test_controllers_evaluate(tmp_path, agent):
    row = evaluate.evaluate(agent, 2, tmp_path, env_kwargs={"max_episode_steps": 150})
    assert row["episodes"] == 2 and row["max_abs_u"] <= 0.1 + 1e-12
    if agent == "zero":
        assert row["mean_abs_u"] == 0.0


@pytest.mark.slow
def test_rl_zoo3_trains_with_the_hyperparameters_file(tmp_path):
    import subprocess

    root = Path(__file__).resolve().parents[1]
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "ButterflyRoll-v0", "--gym-packages", "butterfly_gym",
           "--conf-file", str(root / "train" / "hyperparams" / "ppo.yml"), "-n", "600", "--log-folder", str(tmp_path), "--device", "cpu"]
    subprocess.run(cmd, check=True, capture_output=True, text=True, timeout=300)
    assert list((tmp_path / "ppo").glob("ButterflyRoll-v0_*/ButterflyRoll-v0.zip"))


def test_rl_zoo3_hyperparameters_match_the_default_config():
    """train/hyperparams/ppo.yml restates the default config's PPO settings for rl-zoo3."""
    import ast

    import yaml

    root = Path(__file__).resolve().parents[1]
    zoo = yaml.safe_load((root / "train" / "hyperparams" / "ppo.yml").read_text())["ButterflyRoll-v0"]
    config = ppo.load_config(ppo.DEFAULT_CONFIG)
    settings = config["ppo"]
    assert zoo["n_envs"] == config["env"]["num_envs"] and zoo["n_timesteps"] == config["total_timesteps"]
    for key in ("n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "clip_range", "ent_coef"):
        assert zoo[key] == settings[key], key
    schedule, rate = zoo["learning_rate"].split("_") if isinstance(zoo["learning_rate"], str) else ("", zoo["learning_rate"])
    assert (schedule == "lin") == settings["anneal_lr"] and float(rate) == float(settings["learning_rate"])
    call = ast.parse(zoo["policy_kwargs"], mode="eval").body
    assert {k.arg: ast.literal_eval(k.value) for k in call.keywords} == settings["policy_kwargs"]
    assert zoo["vec_env_wrapper"] == [{"butterfly_gym.sb3.VecActionHistory": {"length": config["env"]["action_history"]}}]
    normalize = ast.literal_eval(zoo["normalize"])
    assert normalize == {"norm_obs": config["normalize"]["obs"], "norm_reward": config["normalize"]["reward"],
                         "gamma": config["normalize"]["gamma"]}


@pytest.mark.parametrize("model", ["ppo_default", "ppo_fast"])
@pytest.mark.parametrize("env_kwargs, least", [({}, 1.0), ({"domain_randomization": "robot"}, 0.9)])
def test_committed_default_model_rolls_the_ball(tmp_path, model, env_kwargs, least):
    # whole 20 s episodes on test seeds, stepped together: docs/training.md and
    # docs/fast_training.md report 100% on both
    folder = Path(__file__).resolve().parents[1] / "models" / model
    row = evaluate.evaluate("ppo", 20, tmp_path, policy=folder, env_kwargs=env_kwargs)
    assert row["success"] >= least and row["laps"] > 5.0, row


def test_committed_real_pace_model_rolls_the_calibrated_robot_at_its_pace(tmp_path):
    # docs/sensors.md: 100% on test seeds under the calibrated distribution, 1.44-1.46 s per half
    # lap, mean |u| 0.007-0.009 N m; the real-pace goals: half lap 1.2-2.1 s, mean |u| <= 0.03
    folder = Path(__file__).resolve().parents[1] / "models" / "ppo_real_pace_state"
    row = evaluate.evaluate("ppo", 10, tmp_path, policy=folder, env_kwargs={"robot": "ntnu-2021", "domain_randomization": "robot"})
    assert row["success"] >= 0.9 and 1.2 <= row["half_lap_s"] <= 2.1 and row["mean_abs_u"] <= 0.03, row
    assert row["flight_fraction"] == 0.0 and row["slip_fraction"] <= 0.02, row


def test_committed_sensor_student_rolls_the_calibrated_robot_on_the_sensors(tmp_path):
    # docs/sensors.md: 100% of 30 test seeds under the calibrated distribution on the sensors
    folder = Path(__file__).resolve().parents[1] / "models" / "dagger_real_pace"
    row = evaluate.evaluate("ppo", 10, tmp_path, policy=folder, env_kwargs={"robot": "ntnu-2021", "domain_randomization": "robot"})
    assert row["env_kwargs"]["observation_mode"] == repr("sensors")
    assert row["success"] >= 0.9 and 1.2 <= row["half_lap_s"] <= 2.1 and row["mean_abs_u"] <= 0.03, row


def test_committed_command_model_holds_and_follows_its_commands_on_the_calibrated_robot(tmp_path):
    # docs/training.md: on test seeds of ntnu-2021, 1.5 rad/s held at 1.00-1.03 of the command,
    # and every change of a command changing every 5 s followed within 2 s, with no drop
    folder = Path(__file__).resolve().parents[1] / "models" / "ppo_real_command"
    cases = [("1.5 rad/s backward", {"command_speeds": (1.5, 1.5), "direction": "backward"}), evaluate.SWITCH_CASE]
    held, switching = evaluate.corners("ppo", 6, tmp_path, policy=folder, cases=cases, name="commands",
                                       extra={"robot": "ntnu-2021"})
    assert held["success"] == 1.0 and abs(np.pi / held["half_lap_s"] / 1.5 - 1.0) <= 0.1, held
    assert switching["drop"] == 0.0 and switching["changes"] >= 12 and switching["followed_within_2s"] >= 0.9, switching


def small_config():
    """The default recipe (robot distribution, curriculum), a few thousand steps of it."""
    config = ppo.load_config(ppo.DEFAULT_CONFIG)
    config.update(total_timesteps=2048, checkpoint_every_steps=1024)
    config["env"].update(num_envs=4, max_episode_steps=200)
    config["ppo"].update(n_steps=256, batch_size=256, n_epochs=1)
    config["eval"].update(every_steps=1024, episodes=2)
    return config


@pytest.mark.slow
def test_sweep_trains_selects_on_validation_and_tabulates(tmp_path):
    config_file = tmp_path / "small.yaml"
    config_file.write_text(ppo.yaml.safe_dump(small_config()))
    sweep.main(["--config", str(config_file), "--seeds", "2", "--workers", "2", "--output", str(tmp_path / "sweep"),
                "--episodes", "3", "--validation-episodes", "2"])
    result = ppo.json.loads((tmp_path / "sweep" / "sweep.json").read_text())
    assert result["seeds"] == [0, 1] and len(result["results"]) == 2
    for r in result["results"]:
        # every checkpoint and the final model were scored on validation episodes, and the
        # test rows are over the test episodes
        assert len(r["validation"]) >= 2 and all("score" in v for v in r["validation"])
        assert r["nominal"]["episodes"] == 3 and r["robot"]["episodes"] == 3 and r["stress"]["episodes"] == 3
        assert (Path(r["folder"]) / "selected" / "model.zip").exists()
    text = (tmp_path / "sweep" / "sweep.md").read_text()
    assert "IQM success, default env" in text and "IQM success, stress" in text and "| 1 |" in text


def test_iqm_and_its_interval():
    iqm, lo, hi = sweep.iqm_interval([0.0, 0.5, 0.6, 0.7, 1.0])
    assert iqm == pytest.approx((0.5 + 0.6 + 0.7) / 3) and lo <= iqm <= hi and 0.0 <= lo and hi <= 1.0
    assert sweep.iqm_interval([0.9, 0.9]) == (0.9, 0.9, 0.9)


def test_curriculum_widens_the_robot_distribution_as_episodes_succeed():
    from stable_baselines3 import PPO

    from butterfly_gym.sb3 import ButterflyVecEnv

    env = ButterflyVecEnv(2, domain_randomization="robot")
    callback = ppo.Curriculum(start=0.0, step=0.25, threshold=0.5, window=4)
    from stable_baselines3.common.logger import configure

    model = PPO("MlpPolicy", env, n_steps=64, batch_size=64)
    model.set_logger(configure(None, []))
    callback.init_callback(model)
    callback.on_training_start({}, {})
    assert env.robot_scale == 0.0
    success = {"TimeLimit.truncated": True, "laps": 3.5}
    drop = {"TimeLimit.truncated": False, "laps": 0.2}
    for infos in ([drop, drop], [success, drop]):
        callback.update_locals({"dones": [True, True], "infos": infos})
        callback.on_step()
    assert env.robot_scale == 0.0, "one success in four"
    callback.update_locals({"dones": [True, True], "infos": [success, success]})
    callback.on_step()
    assert env.robot_scale == 0.25, "three successes in the last four"


def test_curriculum_slows_the_gait_once_the_distribution_is_full():
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import configure

    from butterfly_gym.sb3 import ButterflyVecEnv

    env = ButterflyVecEnv(2, domain_randomization="robot", target_speed=6.0)
    callback = ppo.Curriculum(start=0.5, step=0.5, threshold=1.0, window=2, target_speeds=[5.0, 4.0])
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=64)
    model.set_logger(configure(None, []))
    callback.init_callback(model)
    callback.on_training_start({}, {})
    success = {"TimeLimit.truncated": True, "laps": 3.5}
    seen = []
    for _ in range(4):
        callback.update_locals({"dones": [True, True], "infos": [success, success]})
        callback.on_step()
        seen.append((env.robot_scale, env.config.target_speed))
    assert seen == [(1.0, 6.0), (1.0, 5.0), (1.0, 4.0), (1.0, 4.0)]


def test_a_new_target_speed_gives_the_rewards_of_an_env_made_with_it():
    from butterfly_gym.sb3 import ButterflyVecEnv

    def rewards(target, set_to=None):
        env = ButterflyVecEnv(2, target_speed=target)
        env.seed(3)
        env.reset()
        if set_to is not None:
            env.set_target_speed(set_to)
        rng = np.random.default_rng(0)
        return np.concatenate([env.step(rng.uniform(-1, 1, (2, 1)))[1] for _ in range(60)])

    np.testing.assert_array_equal(rewards(6.0, set_to=2.0), rewards(2.0))
    assert not np.array_equal(rewards(6.0), rewards(2.0))


def test_corners_and_curves_write_their_outputs(tmp_path):
    rows = evaluate.corners("zero", 2, tmp_path, max_episode_steps=50)
    assert [r["agent"] for r in rows] == [label for label, _ in evaluate.CORNERS]
    data = evaluate.curves("zero", 2, tmp_path, max_episode_steps=50)
    for name in ("frame_inertia", "friction", "restitution", "max_torque", "outline"):
        # no torque rolls no laps: every point of every curve is 0% success
        assert (tmp_path / f"curve_{name}.png").exists() and all(p["success"] == 0.0 for p in data[name])
    assert (tmp_path / "corners.json").exists() and (tmp_path / "curves.json").exists()
    joint = evaluate.corners("zero", 1, tmp_path, max_episode_steps=20, cases=evaluate.joint_corners(), name="joint_corners")
    assert len(joint) == 24 == len({r["agent"] for r in joint}) and (tmp_path / "joint_corners.json").exists()


def test_policy_agent_sees_what_the_training_wrappers_give():
    """Action history and frame stacking in evaluation equal VecActionHistory and VecFrameStack."""
    from stable_baselines3.common.vec_env import VecFrameStack, VecMonitor

    from butterfly_gym import policies
    from butterfly_gym.sb3 import ButterflyVecEnv, VecActionHistory
    from evaluation import PolicyAgent, run_episodes

    def policy(t):
        return np.array([0.3 * np.sin(0.1 * t), -0.2 * np.cos(0.07 * t)])

    class Recorder:
        input_dim = 3 * (13 + 2)

        def __init__(self):
            self.seen = []

        def __call__(self, obs):
            self.seen.append(obs.copy())
            return policy(len(self.seen) - 1).reshape(-1, 1)

    agent = PolicyAgent.__new__(PolicyAgent)
    recorder = Recorder()
    agent.policy, agent.name = policies.Policy(recorder, action_history=2, frame_stack=3), "recorder"
    run_episodes(agent, 2, {}, seed=50, max_episode_steps=40)
    venv = VecFrameStack(VecActionHistory(VecMonitor(ButterflyVecEnv(2, max_episode_steps=40)), 2), 3)
    venv.seed(50)
    obs = venv.reset()
    for t in range(40):
        np.testing.assert_array_equal(recorder.seen[t], obs, err_msg=f"step {t}")
        # float32 actions, as the env's action space and SB3's predict have them
        obs, _, dones, _ = venv.step(policy(t).astype(np.float32).reshape(-1, 1))
        if dones.any():
            break
    assert venv.observation_space.shape == (3 * (13 + 2),)


@pytest.mark.parametrize("mode", ["encoded", "sensors"])
def test_evaluated_controllers_act_on_the_observation_alone(mode):
    """The evaluation's controllers get the observation, never the true state: given a state
    accessor that fails, they still act; and their gait statistics come out."""
    from evaluation import ControllerAgent, run_episodes

    agent = ControllerAgent("classical")
    original = agent.act
    agent.act = lambda obs, states: original(obs, None)
    episodes = run_episodes(agent, 2, {"observation_mode": mode}, seed=60, max_episode_steps=60)
    assert len(episodes) == 2 and all(np.isfinite(e["mean_abs_u"]) and e["mean_abs_u"] > 0 for e in episodes)


def test_calibrated_corners_hold_one_quantity_at_an_end():
    from butterfly_gym.randomization import CALIBRATED_SPREAD
    from butterfly_gym.robot import Robot

    cases = dict(evaluate.calibrated_corners("ntnu-2021"))
    assert cases["calibrated robot"] == {"robot": "ntnu-2021"}
    inertia = Robot.preset("ntnu-2021").params.frame_inertia
    low = CALIBRATED_SPREAD["frame_inertia"][0]
    ranges = cases[f"distribution, frame inertia x{low}"]["robot_ranges"]
    assert ranges["frame_inertia"] == pytest.approx((low * inertia, low * inertia))
    assert cases["distribution, camera latency x1.5"]["robot_ranges"] == {"camera_latency": (1.5, 1.5)}


def test_sensor_corners_move_delay_and_noise_to_the_camera():
    cases = evaluate.sensor_corners()
    assert len(cases) == len(evaluate.CORNERS)
    for label, kwargs in cases:
        assert "latency" not in kwargs and "observation_noise" not in kwargs
        assert "latency" not in kwargs.get("robot_ranges", {})
    late = dict(cases)["camera latency 40 ms"]
    assert late == {"camera_latency": pytest.approx(1.5 * evaluate.TASK_DEFAULTS["camera_latency"])}


def test_gait_beside_a_robot_log_is_drawn(tmp_path):
    from butterfly_gym import Simulator
    from butterfly_gym.robot import Robot
    from butterfly_gym.synthetic_logs import Sensors, write_log

    robot = Robot.preset("ntnu-2021")
    start = Simulator(robot.params, robot.plate()).rolling_state(0.0, 0.0, 1.0, 0.0)
    log = tmp_path / "log.csv"
    write_log(log, robot, lambda t, q, qd: -0.05 * (q[0] - 0.5 * t), 1.5, start, Sensors())
    evaluate.evaluate("zero", 1, tmp_path / "eval", env_kwargs={"max_episode_steps": 100}, gait_logs=[log])
    assert (tmp_path / "eval" / "gait_log.png").stat().st_size > 10_000


def test_command_cases_hold_each_speed_both_ways_and_tabulate_the_speed(tmp_path):
    cases = evaluate.command_cases((2.0, 4.0))
    assert [kw for _, kw in cases] == [{"command_speeds": (v, v), "direction": d} for v in (2.0, 4.0)
                                       for d in ("forward", "backward")]
    rows = evaluate.corners("zero", 1, tmp_path, cases=cases[:2], max_episode_steps=20, name="commands")
    rows[0]["half_lap_s"], rows[1]["half_lap_s"] = np.pi / 1.8, np.pi / 2.2
    rows[0]["rolling_half_lap_s"], rows[1]["rolling_half_lap_s"] = np.pi / 1.9, np.pi / 2.4
    lines = evaluate.command_speed_rows(rows, (2.0,))
    assert lines[2].endswith("| 1.80 | 0.90 | 0.95 |") and lines[3].endswith("| 2.20 | 1.10 | 1.20 |")


def test_rolling_half_laps_leave_out_the_launch():
    from evaluation import run_episodes

    (e,) = run_episodes(evaluate.make_agent("transverse_lqr", None), 1, {}, max_episode_steps=1000)
    # the first half lap holds the launch from rest: longer than the half laps after it
    assert e["laps"] >= 1.5 and e["half_lap_s"] > e["rolling_half_lap_s"] > 0.0, e


def test_follow_times_measure_how_soon_a_change_of_command_is_followed():
    from evaluation import follow_times

    dt = 0.01
    t = np.arange(400) * dt
    # commanded 2 rad/s, then -3 from 1 s on; the ball turns at 1.8 s, and it never reaches the
    # third command (4 rad/s from 3 s on)
    command = np.where(t < 1.0, 2.0, np.where(t < 3.0, -3.0, 4.0))
    speed = np.where(t < 1.8, 2.0, -3.0)
    varphi = np.concatenate([[0.0], np.cumsum(speed[1:] * dt)])
    times = follow_times(list(zip(command, varphi)), dt)
    # the 0.5 s mean is within 10% of -3 once 94% of the window lies past the turn: 0.47 s later
    assert len(times) == 2
    assert times[0] == pytest.approx(0.8 + 0.47, abs=0.015)
    assert times[1] == float("inf")
    # at the time limit the third command had 1 s of the 2 s it is given: left out; a drop (not
    # a time limit) at that point counts it as not followed
    assert follow_times(list(zip(command, varphi)), dt, truncated=True) == times[:1]
    # given 2 s before the episode ends, it counts
    longer = np.concatenate([command, np.full(100, 4.0)]), np.concatenate([varphi, varphi[-1] - 3.0 * dt * np.arange(1, 101)])
    assert follow_times(list(zip(*longer)), dt, truncated=True) == [times[0], float("inf")]


def test_commanded_laps_count_progress_in_each_commanded_direction():
    from evaluation import commanded_laps

    turn = 2.0 * np.pi
    # one lap forward under +3 rad/s, then one lap backward under -3: two laps commanded, none net
    command = np.array([3.0] * 100 + [-3.0] * 100)
    varphi = 0.5 + np.concatenate([np.linspace(turn / 100, turn, 100), turn - np.linspace(turn / 100, turn, 100)])
    assert commanded_laps(list(zip(command, varphi)), 0.5) == pytest.approx(2.0, abs=1e-12)
    # rolling backward under a forward command is progress lost
    assert commanded_laps(list(zip(np.full(200, 3.0), varphi)), 0.5) == pytest.approx(0.0, abs=1e-12)


def test_clean_success_is_success_without_flight_and_with_little_slip():
    from evaluation import CLEAN_SLIP_FRACTION, ControllerAgent, run_episodes

    # the transverse LQR rolls 3 laps in 12 s without slipping; random torques fling the ball
    rolled = run_episodes(ControllerAgent("transverse_lqr"), 3, {}, seed=60, max_episode_steps=1200)
    flung = run_episodes(ControllerAgent("random"), 3, {}, seed=60, max_episode_steps=1200)
    for e in rolled + flung:
        clean = e["success"] and e["flight_fraction"] == 0.0 and e["slip_fraction"] <= CLEAN_SLIP_FRACTION
        assert e["clean_success"] == clean
    assert all(e["clean_success"] for e in rolled)
    assert not any(e["clean_success"] for e in flung)


def test_a_controller_told_the_sensors_estimates_with_each_episodes_own():
    from butterfly_gym.envs.config import BatchBuffers, RollConfig
    from evaluation import ControllerAgent, run_episodes

    kwargs = {"observation_mode": "sensors", "domain_randomization": "robot"}
    told, nominal = ControllerAgent("transverse_lqr", 0.002), ControllerAgent("transverse_lqr")
    for agent in (told, nominal):
        run_episodes(agent, 3, kwargs, seed=7, max_episode_steps=3)
    # the same episodes' draws, as run_episodes seeds them
    config = RollConfig(**kwargs)
    batch = config.batch(3, max_episode_steps=3, autoreset="next_step")
    buffers = BatchBuffers(batch, config.observation_space().dtype)
    for i in range(3):
        buffers.reset(i, 7 + i, None)
        drawn, estimator = batch.sensors(i), told.controllers[i].estimator
        assert estimator.camera_latency == pytest.approx(drawn["camera_latency"] + 0.002, abs=1e-15)
        assert estimator.camera_noise == drawn["camera_noise"] and estimator.encoder_resolution == drawn["encoder_resolution"]
        assert nominal.controllers[i].estimator.camera_latency == config.camera_latency != drawn["camera_latency"]
    # only a controller's estimator can be told them
    with pytest.raises(SystemExit):
        evaluate.main(["--controller", "transverse_lqr", "--known-sensors"])


def test_a_controller_for_the_distributions_sensors_is_told_none_and_learns_the_latency():
    from butterfly_gym.envs.config import RollConfig
    from butterfly_gym.estimation import distribution_settings
    from evaluation import ControllerAgent, run_episodes

    kwargs = {"observation_mode": "sensors", "domain_randomization": "robot"}
    agent = ControllerAgent("transverse_lqr", distribution=True)
    run_episodes(agent, 2, kwargs, seed=7, max_episode_steps=3)
    expected = distribution_settings(RollConfig(**kwargs))
    for controller in agent.controllers:
        estimator = controller.estimator
        assert estimator.camera_noise == expected["camera_noise"]
        assert estimator.latency_spread == expected["latency_spread"]
    with pytest.raises(ValueError, match="one of them"):
        ControllerAgent("transverse_lqr", 0.001, distribution=True)
    with pytest.raises(SystemExit):
        evaluate.main(["--controller", "transverse_lqr", "--distribution-sensors"])
