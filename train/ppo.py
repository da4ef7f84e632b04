"""Train the PPO baseline on ButterflyRoll-v0 from a YAML config.

    python train/ppo.py [--config train/configs/ppo_default.yaml] [--total-timesteps N] [--output DIR]
                        [--library sb3|sbx] [--target-every N [--keep-training]]

Trains with SB3's PPO, or sbx's (SB3's JAX sibling, the same API; ``library: sbx`` in the config
or ``--library sbx``). Uses the native SB3 VecEnv (``butterfly_gym.sb3.ButterflyVecEnv``) with observation and reward
normalization, logs to TensorBoard (``DIR/tb``), evaluates periodically on seeds the training
never uses (``DIR/eval``), saves checkpoints, the normalization statistics
(``DIR/vecnormalize.pkl``), the final model (``DIR/model.zip``) and its numpy export
(``DIR/policy.npz``, :mod:`butterfly_gym.policies`). ``DIR/summary.json`` gives the steps per
second and where the time went (:class:`target.Stopwatch`); with a ``target`` section in the
config (or ``--target-every N``), the policy is checked every N steps against the time-to-target
goal (:mod:`target`), training stops when it is reached (with ``--keep-training``, or
``stop: false`` in the section, it goes on to the budget), and every check is in the summary.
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
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.vec_env import VecFrameStack, VecMonitor, VecNormalize

from butterfly_gym import MAX_EPISODE_STEPS, mirror, policies
from butterfly_gym.sb3 import ButterflyVecEnv, PrivilegedCriticPolicy, VecActionHistory, VecMirror, VecPhysics
from evaluation import SUCCESS_LAPS
from target import Stopwatch, TimeToTarget

DEFAULT_CONFIG = Path(__file__).parent / "configs" / "ppo_default.yaml"
#: Policy names a config may give beyond SB3's own ("MlpPolicy").
POLICIES = {"PrivilegedCriticPolicy": PrivilegedCriticPolicy}


def load_config(path: Path) -> dict[str, Any]:
    """The YAML config as a dict."""
    with open(path) as f:
        return yaml.safe_load(f)


def make_env(config: dict[str, Any], num_envs: int, seed: int, kwargs: dict[str, Any] | None = None):
    """The native vector env of the config, seeded, its observations extended by the last
    ``env.action_history`` actions, ``env.frame_stack`` of them stacked, with ``env.mirror``
    every backward command mirrored (``VecMirror``), and with ``env.privileged`` the episode's
    physics last (for the critic of ``PrivilegedCriticPolicy``)."""
    env_config = config["env"]
    kwargs = env_config.get("kwargs", {}) if kwargs is None else kwargs
    env = ButterflyVecEnv(num_envs, max_episode_steps=env_config.get("max_episode_steps", MAX_EPISODE_STEPS), **kwargs)
    env.seed(seed)
    env = VecMonitor(env)
    history = env_config.get("action_history", 0)
    if history:
        env = VecActionHistory(env, history)
    stack = env_config.get("frame_stack", 1)
    if stack > 1:
        env = VecFrameStack(env, stack)
    if env_config.get("mirror", False):
        mode = kwargs.get("observation_mode", "encoded")
        env = VecMirror(env, mirror.signs(mode, history, stack), mirror.command_column(mode, history, stack))
    return VecPhysics(env) if env_config.get("privileged", False) else env


class Curriculum(BaseCallback):
    """Widens the robot distribution as the policy succeeds: it starts at width ``start`` and
    grows by ``step`` (up to 1) each time ``threshold`` of the last ``window`` training episodes
    were successes (``SUCCESS_LAPS`` laps without a drop). Then, if ``target_speeds`` [rad/s] are given, each
    further such window moves the reward's target speed to the next of them (a slower gait,
    learned once rolling at the config's speed is)."""

    def __init__(self, start: float = 0.0, step: float = 0.1, threshold: float = 0.8, window: int = 64,
                 target_speeds: list[float] | None = None) -> None:
        super().__init__()
        self.scale, self.step, self.threshold, self.window = float(start), float(step), float(threshold), int(window)
        self.target_speeds = [float(v) for v in target_speeds or []]
        self.outcomes: list[bool] = []
        self.target_speed: float | None = None

    def _on_training_start(self) -> None:
        env = self.training_env.unwrapped
        env.set_robot_scale(self.scale)
        self.target_speed = env.config.target_speed

    def _on_step(self) -> bool:
        infos = self.locals["infos"]
        for i in np.flatnonzero(self.locals["dones"]):
            self.outcomes.append(bool(infos[i].get("TimeLimit.truncated", False) and infos[i]["laps"] >= SUCCESS_LAPS))
        widening = self.scale < 1.0
        if (widening or self.target_speeds) and len(self.outcomes) >= self.window:
            if sum(self.outcomes[-self.window:]) >= self.threshold * self.window:
                env = self.training_env.unwrapped
                if widening:
                    self.scale = min(1.0, self.scale + self.step)
                    env.set_robot_scale(self.scale)
                else:
                    self.target_speed = self.target_speeds.pop(0)
                    env.set_target_speed(self.target_speed)
                self.outcomes.clear()
        self.logger.record("curriculum/scale", self.scale)
        if self.target_speed is not None:
            self.logger.record("curriculum/target_speed", self.target_speed)
        return True


def learning_rate(ppo: dict[str, Any]):
    """The learning rate, decaying linearly to 0 over training when ``anneal_lr``."""
    rate = float(ppo.pop("learning_rate"))
    return (lambda progress: progress * rate) if ppo.pop("anneal_lr", False) else rate


def train(config: dict[str, Any], output: Path, progress_bar: bool = True):
    """Trains PPO as the config says and saves everything under ``output``."""
    output.mkdir(parents=True, exist_ok=True)
    (output / "config.yaml").write_text(yaml.safe_dump(config))
    norm = config["normalize"]
    env = VecNormalize(make_env(config, config["env"]["num_envs"], config["seed"]),
                       norm_obs=norm["obs"], norm_reward=norm["reward"], gamma=norm["gamma"])
    evaluation = config["eval"]
    # the validation episodes step together, one per sub-env
    eval_env = VecNormalize(make_env(config, evaluation["episodes"], evaluation["seed"], evaluation.get("kwargs")),
                            norm_obs=norm["obs"], norm_reward=False, training=False)
    eval_env.obs_rms = env.obs_rms
    steps_per_call = config["env"]["num_envs"]
    callbacks = [
        EvalCallback(eval_env, n_eval_episodes=evaluation["episodes"], eval_freq=max(evaluation["every_steps"] // steps_per_call, 1),
                     log_path=str(output / "eval"), best_model_save_path=str(output / "best"), deterministic=True, verbose=0),
        CheckpointCallback(save_freq=max(config["checkpoint_every_steps"] // steps_per_call, 1), save_path=str(output / "checkpoints"),
                           name_prefix="ppo", save_vecnormalize=True),
    ]
    if "curriculum" in config:
        callbacks.append(Curriculum(**config["curriculum"]))
    stopwatch = Stopwatch()
    target = TimeToTarget(config, **config["target"]) if "target" in config else None
    callbacks += [stopwatch] if target is None else [stopwatch, target]
    ppo = dict(config["ppo"])
    rate = learning_rate(ppo)
    if "torch_threads" in config:
        torch.set_num_threads(config["torch_threads"])
    policy = ppo.pop("policy")
    model = policies.algorithm(config.get("library", "sb3"))(POLICIES.get(policy, policy), env, learning_rate=rate, seed=config["seed"],
                                                    tensorboard_log=str(output / "tb"), verbose=0, device="cpu", **ppo)
    start = time.perf_counter()
    model.learn(total_timesteps=config["total_timesteps"], callback=callbacks, progress_bar=progress_bar)
    elapsed = time.perf_counter() - start
    model.save(output / "model.zip")
    env.save(str(output / "vecnormalize.pkl"))
    policies.export_sb3(output)
    checking = 0.0 if target is None else target.checking
    summary = {"timesteps": int(model.num_timesteps), "seconds": elapsed - checking,
               "steps_per_second": model.num_timesteps / (elapsed - checking), "split_seconds": stopwatch.report(elapsed - checking)}
    if target is not None:
        summary.update(checks_seconds=checking, time_to_target=target.reached, checks=target.history)
    (output / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary))
    return model


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", type=Path, default=DEFAULT_CONFIG, help="YAML config (default: the default baseline)")
    parser.add_argument("--total-timesteps", type=int, help="override the config's total_timesteps")
    parser.add_argument("--output", type=Path, help="override the config's output folder")
    parser.add_argument("--seed", type=int, help="override the config's seed")
    parser.add_argument("--library", choices=policies.LIBRARIES, help="override the config's library (default sb3)")
    parser.add_argument("--target-every", type=int, help="check the time-to-target goal every N steps, stop when reached")
    parser.add_argument("--keep-training", action="store_true", help="with --target-every: train on to the budget once reached")
    parser.add_argument("--no-progress-bar", action="store_true", help="no progress bar (for logs)")
    args = parser.parse_args(argv)
    config = load_config(args.config)
    if args.total_timesteps is not None:
        config["total_timesteps"] = args.total_timesteps
    if args.seed is not None:
        config["seed"] = args.seed
    if args.library is not None:
        config["library"] = args.library
    if args.target_every is not None:
        config["target"] = {**config.get("target", {}), "every_steps": args.target_every}
    if args.keep_training:
        if "target" not in config:
            raise ValueError("--keep-training needs --target-every N or a target section in the config")
        config["target"]["stop"] = False
    output = args.output or Path(config["output"])
    train(config, output, progress_bar=not args.no_progress_bar)


if __name__ == "__main__":
    main()
