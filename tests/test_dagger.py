"""``train/dagger.py``: a student on the sensors taught by an exact-state teacher, saved as a
numpy policy whose observation a loader rebuilds; and evaluation with a saved policy's task."""

import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "train"))

import dagger  # noqa: E402

import evaluate  # noqa: E402
from butterfly_gym import policies  # noqa: E402

ENV_KWARGS = {"command_speeds": [2.0, 2.4], "domain_randomization": "robot", "torque_cost": 0.1}


def linear_teacher(folder: Path) -> Path:
    """A teacher on the encoded state whose action is 0.8 sin(theta) (the encoded column 0): a
    function of what the encoder shows too, so that a student on the sensors can learn it."""
    folder.mkdir(parents=True)
    weight = np.zeros((1, 14), dtype=np.float32)
    weight[0, 0] = 0.8
    policies.save(folder / "policy.npz", [(weight, np.zeros(1, dtype=np.float32), "none")])
    env = {"num_envs": 4, "frame_stack": 1, "action_history": 0, "kwargs": ENV_KWARGS}
    (folder / "config.yaml").write_text(yaml.safe_dump({"env": env}))
    return folder


def test_the_student_learns_the_teacher_and_loads_on_the_sensors(tmp_path):
    config = {"teacher": str(linear_teacher(tmp_path / "teacher")), "env": {"num_envs": 4, "frame_stack": 3}, "seed": 3,
              "dagger": {"iterations": 2, "first_steps": 300, "first_epochs": 30, "steps_per_iteration": 100, "beta": 0.5,
                         "epochs": 10, "batch_size": 64, "learning_rate": 3e-3, "net_arch": [16], "max_samples": 10_000},
              "eval": {"episodes": 2, "seed": 10_000}, "output": str(tmp_path / "student")}
    summary = dagger.train(config)
    assert [r["iteration"] for r in summary["iterations"]] == [0, 1]
    assert [r["samples"] for r in summary["iterations"]] == [1200, 1600]
    for r in summary["iterations"]:
        assert r["label_variance"] > 1e-3 and r["loss"] < 0.05 * r["label_variance"], r
    student = policies.load(tmp_path / "student")
    assert student.env_kwargs == {**ENV_KWARGS, "observation_mode": "sensors"} and student.frame_stack == 3
    # the saved student acts on the sensor observation as the teacher does on the state
    from butterfly_gym.sb3 import ButterflyVecEnv

    env = ButterflyVecEnv(4, **student.env_kwargs)
    env.seed(5)
    obs, worst = env.reset(), 0.0
    teacher = policies.load(tmp_path / "teacher")
    for _ in range(50):
        ours, theirs = student(obs), teacher(env.batch.observe_as("encoded"))
        worst = max(worst, float(np.abs(ours - theirs).max()))
        obs, _, dones, _ = env.step(theirs)
        student.reset(dones)
        teacher.reset(dones)
    assert worst < 0.1


def test_collecting_widens_the_ranges_it_is_given_and_reads_the_state_exactly():
    kwargs = {**ENV_KWARGS, "observation_mode": "sensors", "robot_ranges": {"ball_mass": (0.8, 1.2)}}
    collecting = dagger.collecting_kwargs(kwargs, {"teacher_latency": 3, "robot_ranges": {"camera_latency": [0.5, 2.0]}})
    assert collecting["robot_ranges"] == {"ball_mass": (0.8, 1.2), "camera_latency": (0.5, 2.0),
                                          "observation_noise": (0.0, 0.0), "latency": (3, 3)}
    assert {k: v for k, v in collecting.items() if k != "robot_ranges"} == {k: v for k, v in kwargs.items() if k != "robot_ranges"}
    # the episodes draw the wider camera latency, beyond the distribution's 1.5 times the nominal
    from butterfly_gym.envs.config import RollConfig

    config = RollConfig(**collecting)
    batch, obs = config.batch(64), np.zeros(config.observation_space().shape, dtype=np.float32)
    for i in range(64):
        batch.reset(i, obs, seed=i)
    factors = np.array([batch.sensors(i)["camera_latency"] for i in range(64)]) / config.camera_latency
    assert factors.max() > 1.6 and factors.min() >= 0.5 - 1e-12 and factors.max() <= 2.0 + 1e-12, factors


def test_collecting_widens_the_calibrated_spread_by_factors_on_the_robot():
    from butterfly_gym.randomization import CALIBRATED_SPREAD
    from butterfly_gym.robot import as_robot

    kwargs = {"robot": "ntnu-2021", "domain_randomization": "robot", "observation_mode": "sensors"}
    collecting = dagger.collecting_kwargs(kwargs, {"robot_spread": {"frame_inertia": [0.75, 1.25], "ball_mass": [0.6, 1.7]}})
    inertia = as_robot("ntnu-2021").params.frame_inertia
    ranges = collecting["robot_ranges"]
    assert ranges["frame_inertia"] == pytest.approx((0.75 * inertia, 1.25 * inertia), rel=1e-12)
    assert ranges["ball_mass"] == (0.6, 1.7)
    assert "frame_coulomb" not in ranges and CALIBRATED_SPREAD["frame_inertia"] == (0.85, 1.15)
    with pytest.raises(ValueError, match="spread"):
        dagger.collecting_kwargs(kwargs, {"robot_spread": {"frame_mass": [0.5, 2.0]}})
    with pytest.raises(ValueError, match="robot_spread"):
        dagger.collecting_kwargs(ENV_KWARGS, {"robot_spread": {"ball_mass": [0.6, 1.7]}})


def test_a_saved_policy_is_evaluated_on_its_own_task(tmp_path):
    teacher = linear_teacher(tmp_path / "teacher")
    assert evaluate.policy_task(evaluate.make_agent("ppo", teacher)) == {"command_speeds": [2.0, 2.4]}
    assert evaluate.policy_task(evaluate.make_agent("zero", None)) == {}
    row = evaluate.evaluate("ppo", 2, tmp_path / "eval", policy=teacher, env_kwargs={"max_episode_steps": 50})
    assert row["env_kwargs"]["command_speeds"] == repr([2.0, 2.4])
