"""Saved policies, run with numpy alone: ``policies.load(folder)`` gives a :class:`Policy` that
maps the env's observation to its action, with what the policy was trained with around it
(observation normalization, the appended action history, frame stacking), and the env
arguments it was trained on (``policy.env_kwargs``), so that a robot's control computer needs
neither torch nor SB3 nor Ray::

    policy = policies.load("models/ppo_default")
    env = gym.make("ButterflyRoll-v0", **policy.env_kwargs)
    obs, _ = env.reset(seed=0)
    policy.reset()
    obs, *_ = env.step(policy(obs))

A folder holds ``policy.npz`` (the deterministic actor's linear layers ``weight_i``, ``bias_i``
and the activation after each, ``activation_i`` in tanh/relu/none, ``layers`` of them; and,
where it was trained with SB3's ``VecNormalize``, ``obs_mean``, ``obs_var``, ``obs_epsilon``,
``obs_clip``) beside the training's ``config.yaml`` (``env.kwargs``, ``env.action_history``,
``env.frame_stack``, ``env.mirror``). ``python -m butterfly_gym.policies export FOLDER``
writes ``policy.npz`` for an SB3 or sbx run (``model.zip``, ``vecnormalize.pkl``; needs that library);
``train/ppo.py`` writes it at the end of training, ``train/rllib_ppo.py`` for RLlib.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from butterfly_gym import mirror as mirrors

#: The activations an exported layer may have.
ACTIVATIONS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "tanh": np.tanh, "relu": lambda x: np.maximum(x, 0.0), "none": lambda x: x}
#: The normalization entries of ``policy.npz`` (all or none of them).
NORMALIZATION = ("obs_mean", "obs_var", "obs_epsilon", "obs_clip")


class Mlp:
    """The exported actor: linear layers and activations, float32, on a batch of inputs."""

    def __init__(self, layers: list[tuple[np.ndarray, np.ndarray, str]]) -> None:
        for i, (_, _, activation) in enumerate(layers):
            if activation not in ACTIVATIONS:
                raise ValueError(f"layer {i}: activation {activation!r} is not one of {sorted(ACTIVATIONS)}")
        self.layers = [(np.asarray(w, np.float32), np.asarray(b, np.float32), a) for w, b, a in layers]

    @property
    def input_dim(self) -> int:
        """Length of the input the first layer takes."""
        return self.layers[0][0].shape[1]

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=np.float32)
        for weight, bias, activation in self.layers:
            x = ACTIVATIONS[activation](x @ weight.T + bias)
        return x


class Policy:
    """A deterministic policy on the env's observation: ``policy(obs)`` for one env (``obs`` of
    shape ``(dim,)``, an action of shape ``(1,)``) or a batch (``(n, dim)`` to ``(n, 1)``),
    float32 actions in [-1, 1]. It keeps the last ``action_history`` actions and the last
    ``frame_stack`` observations per env, as training appended and stacked them; :meth:`reset`
    starts new episodes (call it after the env's reset). ``net`` maps a batch of what the
    actor reads (its first ``net.input_dim`` columns, after normalization) to actions; a critic's
    extra columns (an asymmetric actor-critic's physics) are normalized with the rest in
    training and never read by the actor, so none are needed here."""

    def __init__(self, net: Any, *, normalization: dict[str, Any] | None = None, action_history: int = 0,
                 frame_stack: int = 1, env_kwargs: dict[str, Any] | None = None, name: str = "policy",
                 mirror: bool = False) -> None:
        self.net, self.normalization = net, normalization
        self.action_history, self.frame_stack = int(action_history), int(frame_stack)
        if self.action_history < 0 or self.frame_stack < 1:
            raise ValueError(f"action_history = {action_history} and frame_stack = {frame_stack} are invalid: "
                             "must be >= 0 and >= 1")
        #: The env arguments the policy was trained with (``gym.make(ID, **env_kwargs)``).
        self.env_kwargs = dict(env_kwargs or {})
        #: Whether it meets backward commands mirrored (:mod:`butterfly_gym.mirror`), as trained.
        self.mirror = bool(mirror)
        if self.mirror:
            if self.env_kwargs.get("command_speeds") is None:
                raise ValueError("mirror needs a commanded pace (env_kwargs command_speeds): the command's sign decides")
            mode = self.env_kwargs.get("observation_mode", "encoded")
            self._factors = mirrors.signs(mode, self.action_history, self.frame_stack).astype(np.float64)
            self._column = mirrors.command_column(mode, self.action_history, self.frame_stack)
        self.name = name
        self._history: np.ndarray | None = None
        self._frames: np.ndarray | None = None

    def reset(self, done: Any = None) -> None:
        """New episodes: empty action histories and frame stacks in every env, or in those where
        the bool mask ``done`` (one per env of the batch) is True."""
        if done is None or self._frames is None:
            self._history = self._frames = None
            return
        mask = np.asarray(done, dtype=bool).reshape(-1)
        if mask.shape != (self._frames.shape[0],):
            raise ValueError(f"done must have one entry per env ({self._frames.shape[0]}), got shape {mask.shape}")
        self._history[mask] = 0.0
        self._frames[mask] = 0.0

    def normalize(self, observed: np.ndarray) -> np.ndarray:
        """SB3's ``VecNormalize.normalize_obs`` (identity without normalization)."""
        n = self.normalization
        if n is None:
            return observed
        return np.clip((observed - n["obs_mean"]) / np.sqrt(n["obs_var"] + n["obs_epsilon"]), -n["obs_clip"], n["obs_clip"])

    def __call__(self, obs: Any) -> np.ndarray:
        o = np.asarray(obs, dtype=np.float32)
        single = o.ndim == 1
        action = self.act(*self.stack(o[None, :] if single else o))
        return action[0] if single else action

    def stack(self, obs: Any) -> tuple[np.ndarray, np.ndarray]:
        """Takes a batch of observations ``(n, dim)`` into the frame stacks (with the action
        histories); returns what the actor reads before normalization (float64, mirrored where a
        backward command is) and the mask of mirrored rows. :meth:`act` then acts on it."""
        batch = np.asarray(obs, dtype=np.float32)
        if batch.ndim != 2:
            raise ValueError(f"obs must have shape (dim,) or (num_envs, dim), got {batch.shape}")
        n = batch.shape[0]
        if self._frames is None or self._frames.shape[0] != n:
            self._history = np.zeros((n, self.action_history), dtype=np.float32)
            self._frames = np.zeros((n, self.frame_stack * (batch.shape[1] + self.action_history)), dtype=np.float32)
        full = np.concatenate([batch, self._history], axis=1)
        dim = full.shape[1]
        self._frames = np.roll(self._frames, -dim, axis=1)
        self._frames[:, -dim:] = full
        observed = self._frames.astype(np.float64)
        flip = np.zeros(n, dtype=bool)
        if self.mirror:
            observed, flip = mirrors.mirrored(observed, self._factors, self._column)
        return observed, flip

    def act(self, observed: np.ndarray, flip: np.ndarray, record: bool = True) -> np.ndarray:
        """The actions ``(n, 1)`` on what :meth:`stack` returned; they enter the action history
        unless ``record`` is False (then :meth:`record` the actions the envs took)."""
        n = observed.shape[0]
        if self.normalization is not None:
            extra = len(self.normalization["obs_mean"]) - observed.shape[1]
            observed = np.concatenate([observed, np.zeros((n, max(extra, 0)))], axis=1)
        x = self.normalize(observed)[:, : self.net.input_dim]
        action = np.clip(np.asarray(self.net(x), dtype=np.float32).reshape(n, -1)[:, :1], -1.0, 1.0)
        action[flip] *= -1.0
        if record:
            self.record(action)
        return action

    def record(self, action: Any) -> None:
        """Appends ``action`` ``(n, 1)`` to the action history: the actions the envs took, where
        they were not this policy's own (a teacher labelling a student's rollout)."""
        if self.action_history:
            self._history = np.roll(self._history, -1, axis=1)
            self._history[:, -1] = np.asarray(action, dtype=np.float32).reshape(-1)

def load(folder: str | Path) -> Policy:
    """The policy saved in ``folder`` (``policy.npz`` and ``config.yaml``; see the module)."""
    import yaml

    folder = Path(folder)
    path = folder / "policy.npz"
    if not path.exists():
        hint = f" (an SB3 run: python -m butterfly_gym.policies export {folder})" if (folder / "model.zip").exists() else ""
        raise FileNotFoundError(f"{path} does not exist{hint}")
    with np.load(path) as data:
        layers = [(data[f"weight_{i}"], data[f"bias_{i}"], str(data[f"activation_{i}"])) for i in range(int(data["layers"]))]
        present = [k for k in NORMALIZATION if k in data]
        if present and len(present) != len(NORMALIZATION):
            raise ValueError(f"{path}: normalization needs all of {NORMALIZATION}, has {present}")
        normalization = {k: np.asarray(data[k], dtype=np.float64) for k in present} or None
    config_file = folder / "config.yaml"
    config = yaml.safe_load(config_file.read_text()) if config_file.exists() else {}
    env = config.get("env", {})
    return Policy(Mlp(layers), normalization=normalization, action_history=env.get("action_history", 0),
                  frame_stack=env.get("frame_stack", 1), env_kwargs=env.get("kwargs", {}), name=folder.name,
                  mirror=env.get("mirror", False))


def torch_layers(modules: Iterable[Any]) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """The linear layers of torch ``modules`` (in order) with the activation after each."""
    import torch

    layers: list[list[Any]] = []
    for part in modules:
        for leaf in (m for m in part.modules() if not list(m.children())):
            if isinstance(leaf, torch.nn.Linear):
                layers.append([leaf.weight.detach().cpu().numpy(), leaf.bias.detach().cpu().numpy(), "none"])
            elif isinstance(leaf, (torch.nn.Tanh, torch.nn.ReLU)) and layers:
                layers[-1][2] = "tanh" if isinstance(leaf, torch.nn.Tanh) else "relu"
            elif not isinstance(leaf, (torch.nn.Flatten, torch.nn.Identity)):
                raise ValueError(f"cannot export a policy with a {type(leaf).__name__} layer")
    return [tuple(layer) for layer in layers]


def save(path: str | Path, layers: list[tuple[np.ndarray, np.ndarray, str]], normalization: dict[str, Any] | None = None) -> None:
    """Writes ``policy.npz``: the layers, and the observation normalization if given."""
    arrays: dict[str, np.ndarray] = {"layers": np.array(len(layers))}
    for i, (weight, bias, activation) in enumerate(layers):
        arrays[f"weight_{i}"], arrays[f"bias_{i}"], arrays[f"activation_{i}"] = weight, bias, np.array(activation)
    if normalization is not None:
        arrays.update({k: np.asarray(normalization[k]) for k in NORMALIZATION})
    np.savez(path, **arrays)


#: The training libraries a run's ``config.yaml`` may name (``library``; default ``sb3``).
LIBRARIES = ("sb3", "sbx")


def algorithm(library: str):
    """The PPO class of ``library`` (one of :data:`LIBRARIES`; needs that library)."""
    if library not in LIBRARIES:
        raise ValueError(f"library must be one of {LIBRARIES}, got {library!r}")
    if library == "sbx":
        from sbx import PPO
    else:
        from stable_baselines3 import PPO
    return PPO


def flax_layers(params: dict[str, Any], activation: str = "tanh") -> list[tuple[np.ndarray, np.ndarray, str]]:
    """The dense layers ``Dense_0``, ``Dense_1``, ... of a flax MLP's ``params`` (sbx's actor:
    ``activation`` after each hidden layer, none after the last)."""
    names = sorted((k for k in params if k.startswith("Dense_")), key=lambda k: int(k.split("_")[1]))
    return [(np.asarray(params[k]["kernel"]).T, np.asarray(params[k]["bias"]), activation if i < len(names) - 1 else "none")
            for i, k in enumerate(names)]


def model_layers(model: Any) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """The deterministic actor of a PPO model of SB3 (torch) or sbx (JAX), as exported layers."""
    policy = model.policy
    if hasattr(policy, "actor_state"):
        # told apart by what they compute: a loaded model's jitted activation has lost its name
        probe = np.array([-2.0, -0.5, 0.25, 3.0], dtype=np.float32)
        found = [name for name, f in ACTIVATIONS.items() if np.allclose(np.asarray(policy.activation_fn(probe)), f(probe), atol=1e-6)]
        if not found:
            raise ValueError(f"cannot export an sbx actor whose activation is none of {sorted(ACTIVATIONS)}")
        return flax_layers(policy.actor_state.params["params"], found[0])
    return torch_layers([policy.mlp_extractor.policy_net, policy.action_net])


def vecnormalize_entries(norm: Any) -> dict[str, Any]:
    """The normalization entries of SB3's ``VecNormalize`` ``norm``."""
    return {"obs_mean": norm.obs_rms.mean, "obs_var": norm.obs_rms.var, "obs_epsilon": norm.epsilon, "obs_clip": norm.clip_obs}


def export_sb3(folder: str | Path) -> Path:
    """Writes ``folder/policy.npz`` from a PPO run's ``model.zip`` (SB3's, or sbx's where its
    ``config.yaml`` says ``library: sbx``) and (if there) ``vecnormalize.pkl``: the actor's layers
    to the Gaussian's mean and the normalization."""
    import pickle

    import yaml

    folder = Path(folder)
    config_file = folder / "config.yaml"
    library = (yaml.safe_load(config_file.read_text()) or {}).get("library", "sb3") if config_file.exists() else "sb3"
    layers = model_layers(algorithm(library).load(folder / "model.zip", device="cpu"))
    normalization = None
    if (folder / "vecnormalize.pkl").exists():
        with open(folder / "vecnormalize.pkl", "rb") as f:
            normalization = vecnormalize_entries(pickle.load(f))
    save(folder / "policy.npz", layers, normalization)
    return folder / "policy.npz"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m butterfly_gym.policies", description="Export saved policies.")
    sub = parser.add_subparsers(dest="command", required=True)
    export = sub.add_parser("export", help="write FOLDER/policy.npz from an SB3 run (model.zip, vecnormalize.pkl)")
    export.add_argument("folder", type=Path)
    args = parser.parse_args(argv)
    print(export_sb3(args.folder))


if __name__ == "__main__":
    main()
