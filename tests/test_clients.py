"""The env under the RL libraries its users bring, each with its own wrapper and checker and no
wrapper of ours in between: TorchRL, skrl, Tianshou, PufferLib, and Gymnasium's own checker.
The libraries are the ``clients`` extra (``pip install -e ".[clients]"``, installed by CI)."""

import gymnasium as gym
import numpy as np
import pytest

import butterfly_gym  # noqa: F401

ID = "ButterflyRoll-v0"


def native(num_envs, **kwargs):
    return gym.make_vec(ID, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)


def single_run(seed, actions, limit):
    """Observations of a single env under ``actions``, seeded ``seed`` and then reset (without a
    seed, so that its generator continues: a client's ``set_seed`` then its rollout's reset),
    and reset so after each end and at the time limit ``limit``."""
    env = gym.make(ID, max_episode_steps=limit)
    env.reset(seed=seed)
    obs, _ = env.reset()
    out = [obs]
    for a in actions:
        obs, _, terminated, truncated, _ = env.step(a)
        out.append(obs)
        if terminated or truncated:
            obs, _ = env.reset()
            out.append(obs)
    return out


# ---------------------------------------------------------------- Gymnasium


def test_gymnasium_check_env_passes_on_the_unwrapped_env():
    from gymnasium.utils.env_checker import check_env

    check_env(gym.make(ID).unwrapped)
    # without pygame (the render extra), skip the human-mode render check
    check_env(gym.make(ID, render_mode="rgb_array").unwrapped, skip_render_check=True)


# ---------------------------------------------------------------- TorchRL


@pytest.fixture(scope="module")
def torchrl():
    return pytest.importorskip("torchrl")


def test_torchrl_check_env_specs_on_gym_env(torchrl):
    from torchrl.envs import GymEnv
    from torchrl.envs.utils import check_env_specs

    # num_envs: TorchRL's own AsyncVectorEnv, whose spawned workers import the module the id names
    single = GymEnv(ID)
    single.auto_register_info_dict()  # TorchRL reads a single env's info only when asked
    for env in (single, GymEnv(f"butterfly_gym:{ID}", num_envs=2)):
        env.set_seed(0)
        check_env_specs(env)
        td = env.rollout(5)
        assert td["next", "mode"].dtype.is_floating_point is False and td["next", "q"].shape[-1] == 4
        env.close()


@pytest.mark.parametrize("mode", ["SameStep", "Disabled"])
def test_torchrl_check_env_specs_on_the_native_batch(torchrl, mode):
    from torchrl.envs import GymWrapper
    from torchrl.envs.utils import check_env_specs

    env = GymWrapper(native(3, autoreset_mode=mode))
    env.set_seed(0)
    check_env_specs(env)


def test_torchrl_partial_resets_over_the_native_batch_equal_single_envs(torchrl):
    import torch
    from torchrl.envs import GymWrapper

    limit, steps, n = 7, 30, 3
    env = GymWrapper(native(n, autoreset_mode="Disabled", max_episode_steps=limit))
    env.auto_register_info_dict()
    env.set_seed(100)
    torch.manual_seed(0)
    td = env.rollout(steps, break_when_any_done=False)
    assert td["next", "truncated"].sum() >= n * (steps // limit), "no partial resets exercised"
    for i in range(n):
        actions = td["action"][i].numpy()
        want = single_run(100 + i, actions, limit)
        # each step's observation, and after an end the new episode's first
        got = [td["observation"][i, 0].numpy()]
        for t in range(steps):
            got.append(td["next", "observation"][i, t].numpy())
            if td["next", "done"][i, t]:
                got.append(td["observation"][i, t + 1].numpy() if t + 1 < steps else want[len(got)])
        assert len(got) == len(want)
        for j, (a, b) in enumerate(zip(got, want)):
            np.testing.assert_array_equal(a, b, err_msg=f"env {i}, observation {j}")
        mode = td["next", "mode"][i].numpy()
        assert mode.dtype == np.int64 and set(mode.ravel()) <= {0, 1, 2}


# ---------------------------------------------------------------- skrl


@pytest.fixture(scope="module")
def skrl():
    return pytest.importorskip("skrl")


def skrl_ppo_parameters(env, steps):
    """The policy's parameters after ``steps`` timesteps of skrl's PPO on ``env``."""
    import torch
    from skrl.agents.torch.ppo import PPO, PPO_CFG
    from skrl.envs.wrappers.torch import wrap_env
    from skrl.memories.torch import RandomMemory
    from skrl.models.torch import DeterministicMixin, GaussianMixin, Model
    from skrl.trainers.torch import SequentialTrainer
    from skrl.utils import set_seed

    class Policy(GaussianMixin, Model):
        def __init__(self, observation_space, action_space, device):
            Model.__init__(self, observation_space=observation_space, action_space=action_space, device=device)
            GaussianMixin.__init__(self, clip_actions=True)
            self.net = torch.nn.Sequential(torch.nn.Linear(self.num_observations, 32), torch.nn.Tanh(),
                                           torch.nn.Linear(32, self.num_actions))
            self.log_std = torch.nn.Parameter(torch.zeros(self.num_actions))

        def compute(self, inputs, role=""):
            return self.net(inputs["observations"]), {"log_std": self.log_std}

    class Value(DeterministicMixin, Model):
        def __init__(self, observation_space, action_space, device):
            Model.__init__(self, observation_space=observation_space, action_space=action_space, device=device)
            DeterministicMixin.__init__(self)
            self.net = torch.nn.Sequential(torch.nn.Linear(self.num_observations, 32), torch.nn.Tanh(), torch.nn.Linear(32, 1))

        def compute(self, inputs, role=""):
            return self.net(inputs["observations"]), {}

    set_seed(3)
    env = wrap_env(env, verbose=False)
    device = env.device
    memory = RandomMemory(memory_size=32, num_envs=env.num_envs, device=device)
    models = {"policy": Policy(env.observation_space, env.action_space, device),
              "value": Value(env.observation_space, env.action_space, device)}
    cfg = PPO_CFG()
    cfg.rollouts, cfg.learning_epochs, cfg.mini_batches = 32, 2, 2
    cfg.experiment.write_interval = 0
    cfg.experiment.checkpoint_interval = 0
    agent = PPO(models=models, memory=memory, cfg=cfg, observation_space=env.observation_space,
                action_space=env.action_space, device=device)
    SequentialTrainer(env=env, agents=[agent], cfg={"timesteps": steps, "headless": True, "disable_progressbar": True,
                                                           "close_environment_at_exit": False}).train()
    return [p.detach().clone() for p in models["policy"].parameters()]


def test_skrl_ppo_gives_the_same_policy_on_the_native_and_the_sync_vector_env(skrl):
    import torch

    n, steps = 4, 200
    fast = native(n, max_episode_steps=50)
    fast.reset(seed=21)
    sync = gym.vector.SyncVectorEnv([lambda: gym.make(ID, max_episode_steps=50) for _ in range(n)])
    sync.reset(seed=21)
    a, b = skrl_ppo_parameters(fast, steps), skrl_ppo_parameters(sync, steps)
    assert all(torch.equal(x, y) for x, y in zip(a, b))
    # and training moved the policy: the comparison is not of two untouched initializations
    assert not torch.equal(a[0], skrl_ppo_parameters(native(n, max_episode_steps=50), 0)[0])


def test_skrl_wraps_the_single_env_and_renders_the_batch(skrl):
    import torch
    from skrl.envs.wrappers.torch import wrap_env

    env = wrap_env(gym.make(ID), verbose=False)
    obs, _ = env.reset()
    obs, reward, terminated, truncated, info = env.step(torch.zeros((1, 1)))
    assert obs.shape == (1, 13) and reward.shape == (1, 1) and info["mode"] == 1
    batch = wrap_env(native(2, render_mode="rgb_array"), verbose=False)
    batch.reset()
    frames = batch.render()
    assert len(frames) == 2 and frames[0].dtype == np.uint8


# ---------------------------------------------------------------- Tianshou


@pytest.mark.parametrize("kind", ["DummyVectorEnv", "SubprocVectorEnv"])
def test_tianshou_vector_envs_equal_single_envs(kind):
    tianshou_env = pytest.importorskip("tianshou.env")
    # a subprocess worker imports the module the id names
    venv = getattr(tianshou_env, kind)([lambda: gym.make(f"butterfly_gym:{ID}") for _ in range(2)])
    venv.seed([3, 4])
    obs, infos = venv.reset()
    want = [gym.make(ID) for _ in range(2)]
    for env, s in zip(want, (3, 4)):
        env.reset(seed=s)
        env.reset()
    for t in range(20):
        a = np.full((2, 1), 0.1 * (t % 5) - 0.2, dtype=np.float32)
        obs, reward, terminated, truncated, infos = venv.step(a)
        for i, env in enumerate(want):
            o, r, *_, info = env.step(a[i])
            np.testing.assert_array_equal(obs[i], o)
            assert reward[i] == r and infos[i]["mode"] == info["mode"]
    obs, _ = venv.reset(env_id=[1])
    np.testing.assert_array_equal(obs[0], want[1].reset()[0])
    venv.close()


# ---------------------------------------------------------------- PufferLib


def test_pufferlib_emulation_keeps_observations_and_info():
    emulation = pytest.importorskip("pufferlib.emulation")
    vector = pytest.importorskip("pufferlib.vector")

    def make(**kwargs):
        return emulation.GymnasiumPufferEnv(env_creator=lambda: gym.make(ID), **kwargs)

    env = make()
    obs, info = env.reset(seed=3)
    want, want_info = gym.make(ID).reset(seed=3)
    np.testing.assert_array_equal(obs[0], want)
    assert info.keys() == want_info.keys() and info["mode"] == want_info["mode"]
    venv = vector.make(make, backend=vector.Serial, num_envs=2)
    obs, infos = venv.reset(seed=3)
    np.testing.assert_array_equal(obs[0], want)
    venv.send(np.zeros((2, 1), dtype=np.float32))
    obs, reward, terminated, truncated, *_ = venv.recv()
    single = gym.make(ID)
    single.reset(seed=3)
    o, r, *_ = single.step(np.zeros(1, dtype=np.float32))
    np.testing.assert_array_equal(obs[0], o)
    assert reward[0] == np.float32(r)
    venv.close()


def test_the_native_puffer_env_steps_each_episode_as_a_single_env_until_it_ends():
    vector = pytest.importorskip("pufferlib.vector")
    from butterfly_gym.puffer import ButterflyPufferEnv

    n, seed = 4, 11
    venv = vector.make(ButterflyPufferEnv, backend=vector.Serial, num_envs=1, env_kwargs={"num_envs": n, "max_episode_steps": 60})
    obs, _ = venv.reset(seed=seed)
    singles = [gym.make(ID, max_episode_steps=60) for _ in range(n)]
    for i, single in enumerate(singles):
        np.testing.assert_array_equal(obs[i], single.reset(seed=seed + i)[0])
    actions = np.random.default_rng(0).uniform(-1, 1, size=(60, n, 1)).astype(np.float32)
    live = np.ones(n, dtype=bool)
    for t in range(60):
        obs, rewards, terminals, truncations, _ = venv.step(actions[t])
        for i in np.flatnonzero(live):
            o, r, terminated, truncated, _ = singles[i].step(actions[t, i])
            assert (terminals[i], truncations[i]) == (terminated, truncated and not terminated), (t, i)
            assert rewards[i] == np.float32(r), (t, i)
            if terminated or truncated:
                live[i] = False
            else:
                np.testing.assert_array_equal(obs[i], o)
    assert not live.any(), "every episode ended within the time limit"
    venv.close()


def test_the_native_puffer_env_rejects_bad_actions():
    pytest.importorskip("pufferlib")
    from butterfly_gym.puffer import ButterflyPufferEnv

    env = ButterflyPufferEnv(num_envs=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must have shape"):
        env.step(np.zeros((3, 1), dtype=np.float32))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full((2, 1), np.nan, dtype=np.float32))
    with pytest.raises(ValueError, match="num_envs"):
        ButterflyPufferEnv(num_envs=0)


def test_pufferl_trains_on_the_native_puffer_env():
    pytest.importorskip("pufferlib.pufferl", exc_type=ImportError,
                        reason="PuffeRL's extension needs pufferlib-core built against this torch")
    import yaml

    from bench.train import TRAINERS
    from bench.trainers import pufferl_rate

    config = yaml.safe_load(TRAINERS["sbx"].read_text())
    config["env"]["num_envs"] = 16
    config["ppo"].update(n_steps=16, batch_size=128, n_epochs=1)
    assert pufferl_rate(config, 512) > 0


def test_the_clients_bench_times_every_installed_interface(tmp_path):
    from bench.__main__ import main

    pytest.importorskip("torchrl")
    results = main(["--seconds", "0.1", "--sections", "clients", "--json", str(tmp_path / "b.json")])["clients"]
    from bench.clients import CASES

    assert list(results) == [label for label, _, _ in CASES]
    # a ratio against a peer in the same run: the native batch outsteps a SyncVectorEnv of singles
    assert results["Gymnasium make_vec (native batch)"] > 1.5 * results["Gymnasium SyncVectorEnv over single envs"], results
