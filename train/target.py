"""Time to target: how long training takes until its policy first rolls the robot distribution.

``TimeToTarget`` is an SB3 callback (it works for sbx too) that every ``every_steps`` env steps
turns the current policy into a numpy :class:`butterfly_gym.policies.Policy` (its normalization
and action history as trained, deterministic) and runs it on ``episodes`` validation episodes
(seeds ``VALIDATION_SEED + i``) of the robot distribution and of its stress end
(``evaluation.STRESS``). The clock is the training's own: checks are timed apart and not counted.
Training stops at the first check that reaches both targets (``stop``). ``Stopwatch`` splits the
training's time into the physics, the rest of our VecEnv's step, the policy's inference while
collecting rollouts, the update, and the rest (the VecEnv wrappers, SB3's rollout buffer, callbacks).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from butterfly_gym import MAX_EPISODE_STEPS, policies
from butterfly_gym.envs.config import check_count
from evaluation import STRESS, VALIDATION_SEED, PolicyAgent, run_episodes, summarize

#: Success rates the target asks for on validation episodes: the robot distribution, its stress end.
TARGET = {"robot": 0.95, "stress": 0.90}
#: What time is split into (seconds each), in the order of :class:`Stopwatch`'s report.
PARTS = ("physics", "env", "inference", "update")


def current_policy(model: Any, config: dict[str, Any]) -> policies.Policy:
    """The model's deterministic actor now, in numpy, with the training's normalization now."""
    norm = model.get_vec_normalize_env()
    env = config["env"]
    return policies.Policy(policies.Mlp(policies.model_layers(model)),
                           normalization=None if norm is None else policies.vecnormalize_entries(norm),
                           action_history=env.get("action_history", 0), frame_stack=env.get("frame_stack", 1),
                           env_kwargs=env.get("kwargs", {}), mirror=env.get("mirror", False))


def distributions(config: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The env arguments of the target's two validation distributions: the config's evaluation
    arguments (the robot distribution at its target speed) and the same at the stress end."""
    robot = dict(config["eval"].get("kwargs", {"domain_randomization": "robot"}))
    return {"robot": robot, "stress": {**robot, **STRESS}}


class TimeToTarget(BaseCallback):
    """Checks the policy against :data:`TARGET` every ``every_steps`` steps (see the module);
    ``history`` holds one row per check, ``reached`` the first row at the target (or None)."""

    def __init__(self, config: dict[str, Any], every_steps: int, episodes: int = 50, stop: bool = True,
                 target: dict[str, float] | None = None) -> None:
        super().__init__()
        self.config, self.stop = config, bool(stop)
        self.every_steps, self.episodes = check_count("every_steps", every_steps, 1), check_count("episodes", episodes, 1)
        self.target = dict(TARGET if target is None else target)
        for name, level in self.target.items():
            if name not in TARGET:
                raise ValueError(f"target names one of {sorted(TARGET)}, got {name!r}")
            if isinstance(level, bool) or not isinstance(level, (int, float)) or not 0.0 <= level <= 1.0:
                raise ValueError(f"target[{name!r}] = {level!r} is invalid: must be a success rate in [0, 1]")
        self.envs = distributions(config)
        self.history: list[dict[str, Any]] = []
        self.reached: dict[str, Any] | None = None
        self.started = self.checking = 0.0
        self.next_check = self.every_steps

    def _on_training_start(self) -> None:
        self.started, self.checking = time.perf_counter(), 0.0

    def training_seconds(self) -> float:
        """Seconds of training so far, checks not counted."""
        return time.perf_counter() - self.started - self.checking

    def check(self) -> dict[str, Any]:
        """One check of the current policy (its row)."""
        agent = PolicyAgent(current_policy(self.model, self.config))
        row: dict[str, Any] = {"steps": int(self.num_timesteps), "seconds": self.training_seconds()}
        for name, kwargs in self.envs.items():
            summary = summarize(name, run_episodes(agent, self.episodes, kwargs, seed=VALIDATION_SEED,
                                                   max_episode_steps=self.config["env"].get("max_episode_steps", MAX_EPISODE_STEPS)))
            row[name], row[f"{name}_clean"] = summary["success"], summary["clean_success"]
        return row

    def _on_step(self) -> bool:
        if self.num_timesteps < self.next_check:
            return True
        self.next_check += self.every_steps
        start = time.perf_counter()
        row = self.check()
        self.history.append(row)
        print(f"target check at {row['steps']:,} steps, {row['seconds']:.0f} s: robot {row['robot']:.0%}, stress {row['stress']:.0%}",
              flush=True)
        self.logger.record("target/robot", row["robot"])
        self.logger.record("target/stress", row["stress"])
        if self.reached is None and all(row[name] >= level for name, level in self.target.items()):
            self.reached = row
        self.checking += time.perf_counter() - start
        return not (self.stop and self.reached is not None)


def timed(function: Callable, seconds: dict[str, float], part: str, wait: bool = False) -> Callable:
    """``function`` adding the seconds it takes to ``seconds[part]`` (with ``wait``, until the
    JAX arrays it returns are ready). It holds nothing else, so that a model whose policy it
    wraps (sbx saves the policy object) still pickles."""
    def run(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        result = function(*args, **kwargs)
        if wait:
            import jax

            result = jax.block_until_ready(result)
        seconds[part] += time.perf_counter() - start
        return result
    return run


class Stopwatch(BaseCallback):
    """Times the parts of :data:`PARTS` of a PPO model's training (SB3 or sbx): the native
    batch's step (physics) and our VecEnv's ``step_wait`` around it (env) by wrapping them, the
    policy's forward pass in rollouts (inference; JAX waited for) likewise, and the update as
    the time from each rollout's end to the next one's start (``train`` and its logging).
    ``seconds`` holds the totals. Nothing it wraps is saved with the model."""

    def __init__(self) -> None:
        super().__init__()
        self.seconds = dict.fromkeys(PARTS, 0.0)
        self.rollout_end: float | None = None

    def _on_training_start(self) -> None:
        env = self.model.get_env().unwrapped
        env._buffers.step = timed(env._buffers.step, self.seconds, "physics")
        env.step_wait = timed(env.step_wait, self.seconds, "env")
        policy = self.model.policy
        if hasattr(policy, "predict_all"):
            policy.predict_all = timed(policy.predict_all, self.seconds, "inference", wait=True)
        else:
            policy.forward = timed(policy.forward, self.seconds, "inference")

    def _on_rollout_start(self) -> None:
        if self.rollout_end is not None:
            self.seconds["update"] += time.perf_counter() - self.rollout_end
            self.rollout_end = None

    def _on_rollout_end(self) -> None:
        self.rollout_end = time.perf_counter()

    def _on_training_end(self) -> None:
        self._on_rollout_start()

    def _on_step(self) -> bool:
        return True

    def report(self, total: float) -> dict[str, float]:
        """Seconds per part of training that took ``total`` seconds: the env's without the
        physics inside it, and ``other`` the rest (the VecEnv wrappers, SB3's rollout buffer and
        callbacks)."""
        out = dict(self.seconds)
        out["env"] -= out["physics"]
        out["other"] = total - sum(self.seconds.values()) + self.seconds["physics"]
        return out
