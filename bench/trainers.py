"""PPO libraries side by side on the native batch at the same settings: env steps per second of
training end to end (rollouts and updates) for SB3 and sbx through ``train/ppo.py`` of the
source checkout, skrl's PPO on the Gymnasium native vector env, and PufferLib 3's trainer
(``pufferlib.pufferl.PuffeRL``) on :class:`butterfly_gym.puffer.ButterflyPufferEnv`, each with the fast path's
batch (``train/configs/ppo_fast.yaml``: its envs, steps per rollout, minibatch size, epochs,
64-64 tanh networks and env arguments), and SB3 also at the baseline's own settings.
"""

from __future__ import annotations

import copy
import tempfile
import time
from pathlib import Path
from typing import Any

from bench.train import TRAIN, TRAINERS
from butterfly_gym import MAX_EPISODE_STEPS

#: How to get PuffeRL, whose C++ extension in pufferlib-core's wheels is built against another
#: torch (and CUDA 12): built from source against the installed torch, CPU only.
PUFFERL_INSTALL = ("PuffeRL needs pufferlib-core built against this torch: PUFFERLIB_DISABLE_CUDA=1 pip install --force-reinstall "
                   "--no-deps --no-build-isolation --no-binary pufferlib-core pufferlib-core")
#: Env steps each library trains for.
STEPS = 400_000
#: The row the others are compared with: SB3 at the baseline's own settings.
BASELINE = "SB3, baseline settings (16 envs, minibatch 256, 10 epochs)"


def ppo_script(config: dict[str, Any], steps: int) -> float:
    """Steps per second of ``train/ppo.py``'s training on ``config`` for ``steps`` steps, its
    start-up (sbx's JIT compilation) included; no evaluation, checkpoints or target checks."""
    import json
    import sys

    sys.path.insert(0, str(TRAIN))
    import ppo

    config = copy.deepcopy(config)
    config.update(total_timesteps=steps, checkpoint_every_steps=10**12)
    config["eval"]["every_steps"] = 10**12
    with tempfile.TemporaryDirectory() as out:
        ppo.train(config, Path(out), progress_bar=False)
        return json.loads((Path(out) / "summary.json").read_text())["steps_per_second"]


def skrl_rate(config: dict[str, Any], steps: int) -> float:
    """Steps per second of skrl's PPO (its SequentialTrainer) on ``gym.make_vec`` of the native
    batch with the config's envs, env arguments and PPO batch settings (64-64 tanh networks),
    after one rollout and update of warm-up."""
    import gymnasium as gym
    import torch
    from skrl.agents.torch.ppo import PPO, PPO_CFG
    from skrl.envs.wrappers.torch import wrap_env
    from skrl.memories.torch import RandomMemory
    from skrl.models.torch import DeterministicMixin, GaussianMixin, Model
    from skrl.trainers.torch import SequentialTrainer

    def mlp(inputs: int, outputs: int) -> torch.nn.Module:
        return torch.nn.Sequential(torch.nn.Linear(inputs, 64), torch.nn.Tanh(), torch.nn.Linear(64, 64), torch.nn.Tanh(),
                                   torch.nn.Linear(64, outputs))

    class Policy(GaussianMixin, Model):
        def __init__(self, observation_space, action_space, device):
            Model.__init__(self, observation_space=observation_space, action_space=action_space, device=device)
            GaussianMixin.__init__(self, clip_actions=True)
            self.net, self.log_std = mlp(self.num_observations, self.num_actions), torch.nn.Parameter(torch.zeros(self.num_actions))

        def compute(self, inputs, role=""):
            return self.net(inputs["observations"]), {"log_std": self.log_std}

    class Value(DeterministicMixin, Model):
        def __init__(self, observation_space, action_space, device):
            Model.__init__(self, observation_space=observation_space, action_space=action_space, device=device)
            DeterministicMixin.__init__(self)
            self.net = mlp(self.num_observations, 1)

        def compute(self, inputs, role=""):
            return self.net(inputs["observations"]), {}

    env_config, settings = config["env"], config["ppo"]
    num_envs, rollout = env_config["num_envs"], settings["n_steps"]
    venv = gym.make_vec("ButterflyRoll-v0", num_envs=num_envs,
                        max_episode_steps=env_config.get("max_episode_steps", MAX_EPISODE_STEPS), **env_config["kwargs"])
    env = wrap_env(venv, verbose=False)
    memory = RandomMemory(memory_size=rollout, num_envs=num_envs, device=env.device)
    models = {"policy": Policy(env.observation_space, env.action_space, env.device),
              "value": Value(env.observation_space, env.action_space, env.device)}
    cfg = PPO_CFG()
    cfg.rollouts, cfg.learning_epochs = rollout, settings["n_epochs"]
    cfg.mini_batches = num_envs * rollout // settings["batch_size"]
    cfg.experiment.write_interval = cfg.experiment.checkpoint_interval = 0
    agent = PPO(models=models, memory=memory, cfg=cfg, observation_space=env.observation_space, action_space=env.action_space,
                device=env.device)

    def train(timesteps: int) -> None:
        SequentialTrainer(env=env, agents=[agent], cfg={"timesteps": timesteps, "headless": True, "disable_progressbar": True,
                                                        "close_environment_at_exit": False}).train()

    train(rollout)
    start = time.perf_counter()
    train(steps // num_envs)
    return (steps // num_envs) * num_envs / (time.perf_counter() - start)


def pufferl_rate(config: dict[str, Any], steps: int) -> float:
    """Steps per second of PufferLib 3's PPO trainer (``PuffeRL``: its ``evaluate`` and ``train``
    in turn, as ``pufferl.train`` runs them) on the native PufferLib env with the config's envs,
    env arguments and PPO settings (steps per rollout as its ``bptt_horizon``, minibatch, epochs,
    learning rate, clipping, entropy and value coefficients; 64-64 tanh actor and critic), after
    one rollout and update of warm-up; its dashboard silenced. PuffeRL clips rewards to [-1, 1]
    and normalizes no observations, so its learning is not the others': only its speed is
    compared."""
    import contextlib
    import io
    import warnings

    import pufferlib.pufferl
    import pufferlib.vector
    import torch

    from butterfly_gym.puffer import ButterflyPufferEnv

    env_config, settings = config["env"], config["ppo"]
    num_envs, rollout = env_config["num_envs"], settings["n_steps"]
    env_kwargs = {"num_envs": num_envs, "max_episode_steps": env_config.get("max_episode_steps", MAX_EPISODE_STEPS),
                  **env_config["kwargs"]}
    vecenv = pufferlib.vector.make(ButterflyPufferEnv, backend=pufferlib.vector.Serial, num_envs=1, env_kwargs=env_kwargs)

    def mlp(inputs: int, outputs: int) -> torch.nn.Module:
        return torch.nn.Sequential(torch.nn.Linear(inputs, 64), torch.nn.Tanh(), torch.nn.Linear(64, 64), torch.nn.Tanh(),
                                   torch.nn.Linear(64, outputs))

    class Policy(torch.nn.Module):
        def __init__(self, observations: int, actions: int) -> None:
            super().__init__()
            self.actor, self.critic = mlp(observations, actions), mlp(observations, 1)
            self.log_std = torch.nn.Parameter(torch.zeros(1, actions))

        def forward_eval(self, observations, state=None):
            mean = self.actor(observations.float())
            return torch.distributions.Normal(mean, self.log_std.exp().expand_as(mean)), self.critic(observations.float())

        forward = forward_eval

    batch = num_envs * rollout
    with tempfile.TemporaryDirectory() as out, contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
        # float32 is its precision: CPU autocast, which it enters either way, is then off
        warnings.filterwarnings("ignore", "In CPU autocast", UserWarning)
        trainer = pufferlib.pufferl.PuffeRL({
            "seed": config.get("seed", 0), "torch_deterministic": False, "device": "cpu", "cpu_offload": False, "use_rnn": False,
            "batch_size": batch, "bptt_horizon": rollout, "minibatch_size": settings["batch_size"],
            "max_minibatch_size": settings["batch_size"], "update_epochs": settings["n_epochs"], "total_timesteps": steps + batch,
            "compile": False, "compile_mode": "default", "compile_fullgraph": False, "optimizer": "adam",
            "learning_rate": float(settings["learning_rate"]), "adam_beta1": 0.9, "adam_beta2": 0.999, "adam_eps": 1e-5,
            "anneal_lr": False, "precision": "float32", "gamma": settings.get("gamma", 0.99),
            "gae_lambda": settings.get("gae_lambda", 0.95),
            "vtrace_rho_clip": 1.0, "vtrace_c_clip": 1.0, "prio_alpha": 0.0, "prio_beta0": 1.0,
            "clip_coef": settings.get("clip_range", 0.2), "vf_clip_coef": 10.0, "vf_coef": settings.get("vf_coef", 0.5),
            "ent_coef": settings.get("ent_coef", 0.0), "max_grad_norm": settings.get("max_grad_norm", 0.5),
            "checkpoint_interval": 10**9, "data_dir": out, "env": "ButterflyRoll-v0",
        }, vecenv, Policy(vecenv.single_observation_space.shape[0], vecenv.single_action_space.shape[0]))
        try:
            trainer.evaluate()
            trainer.train()
            first, start = trainer.global_step, time.perf_counter()
            while trainer.global_step < steps + first:
                trainer.evaluate()
                trainer.train()
            return (trainer.global_step - first) / (time.perf_counter() - start)
        finally:
            trainer.utilization.stop()


def table(steps: int = STEPS) -> dict[str, float]:
    """Env steps per second of training for each library at the fast path's batch settings, and
    SB3 at the baseline's (``train/configs/ppo_default.yaml``); torch on the configs' thread count."""
    import torch
    import yaml

    fast = yaml.safe_load(TRAINERS["sbx"].read_text())
    default = yaml.safe_load(TRAINERS["sb3"].read_text())
    sb3_fast = dict(copy.deepcopy(fast), library="sb3")
    torch.set_num_threads(fast.get("torch_threads", torch.get_num_threads()))
    rates = {
        BASELINE: ppo_script(default, steps),
        "SB3, fast settings": ppo_script(sb3_fast, steps),
        "skrl, fast settings": skrl_rate(fast, steps),
        "sbx, fast settings (ppo_fast)": ppo_script(fast, steps),
    }
    try:
        rates["PufferLib 3 PuffeRL, fast settings"] = pufferl_rate(fast, steps)
    except ImportError as err:
        print(f"PufferLib 3 PuffeRL: skipped ({err}). {PUFFERL_INSTALL}")
    return rates
