"""A policy on what the robot measures, taught by one that reads the state (DAgger).

    python train/dagger.py --config train/configs/dagger_real_pace.yaml

A teacher (a saved policy on the exact-state observation, ``teacher:`` in the config) labels
every state a student visits with its action; the student, an MLP on the sensor observation
with ``env.frame_stack`` observations stacked, learns those labels by regression, and the
states it is trained on come more and more from its own rollouts (DAgger, Ross et al. 2011:
iteration ``i`` executes the teacher's action with probability ``beta ** i``, else the
student's; the first collects ``first_steps`` steps of every env and fits ``first_epochs``,
the others ``steps_per_iteration`` and ``epochs``, each fit from the last one's weights).

Both observe one native batch: the sensors as the env's observation, the exact state by
``Batch.observe_as``, in the very episodes the student sees through its sensors. The env
arguments are the teacher's with ``observation_mode="sensors"``. While collecting, the robot
distribution's ``observation_noise`` (which only the exact-state observations have) is 0, so
that the teacher's labels are a function of the state alone (with the noise drawn, a sixth of
their variance was the teacher's reaction to noise no student can predict: validation loss
2.3e-3 against 3e-5 without), and its ``latency`` is ``env.teacher_latency`` steps (default 0;
3 reads the state about as late as the camera shows the ball); ``env.robot_ranges`` replaces
ranges of the teacher's distribution while collecting (a wider camera latency, say), and
``env.robot_spread`` widens those of the calibrated robot's spread (factors on its values), never in
validation or in the saved policy's task. Collected episodes end after
``env.collect_episode_steps`` steps (default the env's time limit): the launch from rest,
where a student's first errors grow, is then a larger share of the data.

After each iteration the student is evaluated on validation episodes (seeds ``eval.seed + i``)
and the best (success, then clean success; of equals the later) is kept: ``OUTPUT/policy.npz`` and ``config.yaml``
(``butterfly_gym.policies.load`` runs it with numpy), ``summary.json`` (each iteration's
samples, loss and validation figures). Bit for bit on one machine and one torch version.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml

from butterfly_gym import MAX_EPISODE_STEPS, policies
from butterfly_gym.randomization import calibrated_ranges
from butterfly_gym.robot import as_robot
from butterfly_gym.sb3 import ButterflyVecEnv
from evaluation import PolicyAgent, run_episodes, summarize

#: The student's inputs are normalized with these (as SB3's VecNormalize does).
OBS_EPSILON, OBS_CLIP = 1e-8, 10.0


def student_net(input_dim: int, net_arch: list[int]) -> torch.nn.Sequential:
    """The student's MLP: tanh hidden layers, a linear output (the action)."""
    layers: list[torch.nn.Module] = []
    for width in net_arch:
        layers += [torch.nn.Linear(input_dim, width), torch.nn.Tanh()]
        input_dim = width
    return torch.nn.Sequential(*layers, torch.nn.Linear(input_dim, 1))


def as_policy(net: torch.nn.Sequential, normalization: dict[str, Any], frame_stack: int, env_kwargs: dict[str, Any]) -> policies.Policy:
    """The student as the numpy policy it is saved as."""
    return policies.Policy(policies.Mlp(policies.torch_layers([net])), normalization=normalization,
                           frame_stack=frame_stack, env_kwargs=env_kwargs, name="student")


def collecting_kwargs(env_kwargs: dict[str, Any], env_config: dict[str, Any]) -> dict[str, Any]:
    """The env arguments episodes are collected with: the student's, with the ranges of
    ``env_config["robot_ranges"]`` replaced, those of ``env_config["robot_spread"]`` (factors on
    the calibrated robot's values, as ``randomization.CALIBRATED_SPREAD``) too, no observation
    noise and the teacher's latency."""
    late = env_config.get("teacher_latency", 0)
    exact = {"observation_noise": (0.0, 0.0), "latency": (late, late)}
    wider = {name: tuple(pair) for name, pair in (env_config.get("robot_ranges") or {}).items()}
    spread = env_config.get("robot_spread") or {}
    if spread:
        if env_kwargs.get("robot") is None:
            raise ValueError("env.robot_spread: factors on a calibrated robot's values need a teacher given robot=")
        ranges = calibrated_ranges(as_robot(env_kwargs["robot"]).params, spread)
        wider.update({name: ranges[name] for name in spread})
    return {**env_kwargs, "robot_ranges": {**(env_kwargs.get("robot_ranges") or {}), **wider, **exact}}


def collect(env: ButterflyVecEnv, obs: np.ndarray, teacher: policies.Policy, student: policies.Policy, beta: float, steps: int,
            rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``steps`` steps of every env, each action the teacher's with probability ``beta`` else the
    student's; returns the student's inputs, the teacher's actions there, and the last observation."""
    inputs, labels = [], []
    for _ in range(steps):
        observed, flip = student.stack(obs)
        own = student.act(observed, flip)
        taught = teacher.act(*teacher.stack(env.batch.observe_as("encoded")), record=False)
        taken = np.where(rng.random((env.num_envs, 1)) < beta, taught, own)
        teacher.record(taken)
        inputs.append(observed)
        labels.append(taught)
        obs, _, dones, _ = env.step(taken)
        student.reset(dones)
        teacher.reset(dones)
    return np.concatenate(inputs), np.concatenate(labels), obs


def fit(net: torch.nn.Sequential, x: np.ndarray, y: np.ndarray, epochs: int, settings: dict[str, Any],
        generator: torch.Generator) -> float:
    """Regression of ``y`` on ``x`` (the normalized inputs) by Adam over ``epochs``, its learning rate
    annealed to 0 (cosine); the last epoch's mean loss."""
    optimizer = torch.optim.Adam(net.parameters(), lr=settings["learning_rate"])
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, epochs)
    xt, yt = torch.as_tensor(x, dtype=torch.float32), torch.as_tensor(y, dtype=torch.float32)
    loss_sum = 0.0
    for _ in range(epochs):
        order = torch.randperm(len(xt), generator=generator)
        loss_sum = 0.0
        for start in range(0, len(xt), settings["batch_size"]):
            index = order[start:start + settings["batch_size"]]
            loss = torch.nn.functional.mse_loss(net(xt[index]), yt[index])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            loss_sum += float(loss.detach()) * len(index)
        schedule.step()
    return loss_sum / len(xt)


def save(out: Path, net: torch.nn.Sequential, normalization: dict[str, Any], config: dict[str, Any], env_kwargs: dict[str, Any]) -> None:
    """``policy.npz`` and the ``config.yaml`` a loader rebuilds the student's observation from."""
    out.mkdir(parents=True, exist_ok=True)
    policies.save(out / "policy.npz", policies.torch_layers([net]), normalization)
    env = {**config["env"], "action_history": 0, "kwargs": env_kwargs}
    (out / "config.yaml").write_text(yaml.safe_dump({**config, "env": env}, sort_keys=True))


def train(config: dict[str, Any]) -> dict[str, Any]:
    """Runs DAgger as ``config`` says (see the module docstring); returns the summary."""
    out = Path(config["output"])
    teacher = policies.load(config["teacher"])
    env_kwargs = {**teacher.env_kwargs, "observation_mode": "sensors"}
    collecting = collecting_kwargs(env_kwargs, config["env"])
    settings, stack, seed = config["dagger"], config["env"]["frame_stack"], config["seed"]
    torch.manual_seed(seed)
    torch.set_num_threads(config.get("torch_threads", 1))
    generator = torch.Generator().manual_seed(seed)
    rng = np.random.default_rng(seed)
    env = ButterflyVecEnv(config["env"]["num_envs"], max_episode_steps=config["env"].get("collect_episode_steps", MAX_EPISODE_STEPS),
                          **collecting)
    env.seed(seed)
    obs = env.reset()
    dim = env.observation_space.shape[0] * stack
    net = student_net(dim, settings["net_arch"])
    normalization = {"obs_mean": np.zeros(dim), "obs_var": np.ones(dim), "obs_epsilon": OBS_EPSILON, "obs_clip": OBS_CLIP}
    student = as_policy(net, normalization, stack, env_kwargs)
    xs, ys, history, best = [], [], [], None
    began = time.perf_counter()
    for iteration in range(settings["iterations"]):
        beta = settings["beta"] ** iteration
        first = iteration == 0
        steps = settings["first_steps"] if first else settings["steps_per_iteration"]
        x, y, obs = collect(env, obs, teacher, student, beta, steps, rng)
        if first:
            normalization.update(obs_mean=x.mean(axis=0), obs_var=x.var(axis=0))
        xs.append(x)
        ys.append(y)
        data_x = np.concatenate(xs)[-settings["max_samples"]:]
        data_y = np.concatenate(ys)[-settings["max_samples"]:]
        loss = fit(net, student.normalize(data_x), data_y, settings["first_epochs"] if first else settings["epochs"], settings, generator)
        # the rollout goes on with the new weights and the frames it has stacked
        student.net = policies.Mlp(policies.torch_layers([net]))
        episodes = run_episodes(PolicyAgent(as_policy(net, normalization, stack, env_kwargs)), config["eval"]["episodes"],
                                env_kwargs, seed=config["eval"]["seed"])
        row = summarize("student", episodes)
        record = {"iteration": iteration, "beta": beta, "samples": len(data_x), "loss": loss, "label_variance": float(data_y.var()),
                  "seconds": time.perf_counter() - began,
                  **{k: row[k] for k in ("success", "clean_success", "half_lap_s", "mean_abs_u", "slip_fraction", "flight_fraction")}}
        history.append(record)
        print(json.dumps(record), flush=True)
        if best is None or (row["success"], row["clean_success"]) >= (best["success"], best["clean_success"]):
            best = record
            save(out, net, normalization, config, env_kwargs)
    summary = {"best": best, "iterations": history}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="A student policy on the sensors, taught by an exact-state teacher (DAgger).")
    parser.add_argument("--config", type=Path, required=True)
    parser.add_argument("--seed", type=int, help="overrides the config's seed")
    parser.add_argument("--output", type=Path, help="overrides the config's output folder")
    args = parser.parse_args(argv)
    config = yaml.safe_load(args.config.read_text())
    if args.seed is not None:
        config["seed"] = args.seed
    if args.output is not None:
        config["output"] = str(args.output)
    train(config)


if __name__ == "__main__":
    main()
