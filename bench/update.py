"""Where sbx's PPO update goes: ``python -m bench.update`` builds the fast path's model
(``train/configs/ppo_fast.yaml``: its env, normalization, batch and networks), collects a few
rollouts, then times, in one run, sbx's whole update of a rollout (``PPO.train``: the rollout
buffer's shuffling and slicing, one compiled minibatch step per call and the statistics it
reads back after each) per minibatch, and the compiled minibatch step alone on one minibatch
(``PPO._one_update``). The compiled step is the update's floor: a loop with no Python in it
(every epoch and minibatch in one XLA call) could save at most the difference."""

from __future__ import annotations

import statistics
import sys
import time
from typing import Any

from bench.train import TRAIN, TRAINERS


def update_split(config: dict[str, Any] | None = None, rounds: int = 5, steps: int = 100) -> dict[str, float]:
    """Milliseconds per minibatch of the update of ``config`` (a ``train/ppo.py`` config of sbx;
    default the fast path's): ``train`` (the median of ``rounds`` whole updates of one rollout)
    and ``compiled step`` (the mean of ``steps`` calls alone)."""
    import jax
    import yaml
    from stable_baselines3.common.vec_env import VecNormalize

    sys.path.insert(0, str(TRAIN))
    import ppo as script

    config = config or yaml.safe_load(TRAINERS["sbx"].read_text())
    norm, settings = config["normalize"], dict(config["ppo"])
    env = VecNormalize(script.make_env(config, config["env"]["num_envs"], config["seed"]), norm_obs=norm["obs"],
                       norm_reward=norm["reward"], gamma=norm["gamma"])
    rate, policy = script.learning_rate(settings), settings.pop("policy")
    model = script.policies.algorithm("sbx")(policy, env, learning_rate=rate, seed=config["seed"], verbose=0, **settings)
    samples = model.n_steps * model.n_envs
    model.learn(3 * samples)
    minibatches = model.n_epochs * (samples // model.batch_size)
    whole = []
    for _ in range(rounds):
        start = time.perf_counter()
        model.train()
        whole.append((time.perf_counter() - start) / minibatches)
    data = next(model.rollout_buffer.get(model.batch_size))
    batch = {"observations": data.observations.numpy(), "actions": data.actions.numpy(), "advantages": data.advantages.numpy(),
             "returns": data.returns.numpy(), "old_log_prob": data.old_log_prob.numpy(),
             "clip_range": model.clip_range_schedule(model._current_progress_remaining),
             "ent_coef": model.ent_coef, "vf_coef": model.vf_coef, "normalize_advantage": model.normalize_advantage,
             "share_features_extractor": False}
    states = (model.policy.actor_state, model.policy.vf_state)
    states, out = model._one_update(actor_state=states[0], vf_state=states[1], **batch)
    jax.block_until_ready(out)
    start = time.perf_counter()
    for _ in range(steps):
        states, out = model._one_update(actor_state=states[0], vf_state=states[1], **batch)
    jax.block_until_ready(out)
    alone = (time.perf_counter() - start) / steps
    return {"train": 1e3 * statistics.median(whole), "compiled step": 1e3 * alone, "minibatches per rollout": minibatches,
            "samples per rollout": samples}


def main() -> None:
    split = update_split()
    per_sample = split["compiled step"] * split["minibatches per rollout"] / split["samples per rollout"]
    print(f"sbx update, per minibatch: {split['train']:.2f} ms in PPO.train, {split['compiled step']:.2f} ms in the compiled "
          f"step alone ({split['compiled step'] / split['train']:.0%}); the compiled steps alone take {1e3 * per_sample:.1f} us "
          f"per env step, a ceiling of {1e6 / (1e3 * per_sample):,.0f} env steps/s before any physics or inference")


if __name__ == "__main__":
    main()
