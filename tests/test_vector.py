"""The native vector env and the SB3 VecEnv against single envs: bit-for-bit equal."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import butterfly_gym  # noqa: F401
from butterfly_gym.sb3 import ButterflyVecEnv

N = 67  # above the 64 envs from which the batch steps in parallel, and not a multiple of 2 or 3
STEPS = 250
LIMIT = 60


def singles(seeds, **kwargs):
    envs = [gym.make("ButterflyRoll-v0", max_episode_steps=LIMIT, **kwargs) for _ in seeds]
    obs = np.stack([e.reset(seed=s)[0] for e, s in zip(envs, seeds)])
    return envs, obs


def assert_same_info(infos, i, info, where):
    """The vector env's info of sub-env ``i`` has the single env's ``info``: the same keys, the
    same kinds of number, the same values bit for bit."""
    keys = {k for k in infos if not k.startswith("_") and k not in ("final_obs", "final_info")}
    assert keys == set(info), where
    for k, v in info.items():
        expected = np.asarray(v)
        assert infos[k][i].dtype.kind == expected.dtype.kind, (where, k)
        assert infos[k][i].tobytes() == expected.astype(infos[k].dtype).tobytes(), (where, k)


def actions(t):
    return np.random.default_rng(t).uniform(-0.6, 0.6, size=(N, 1)).astype(np.float32)


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_next_step_autoreset_matches_single_envs(threads):
    seeds = list(range(100, 100 + N))
    venv = gym.make_vec("ButterflyRoll-v0", num_envs=N, max_episode_steps=LIMIT, num_threads=threads)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, infos = venv.reset(seed=seeds)
    envs, single_obs = singles(seeds)
    np.testing.assert_array_equal(obs, single_obs)
    for i, s in enumerate(seeds):
        assert_same_info(infos, i, gym.make("ButterflyRoll-v0").reset(seed=s)[1], "reset")
    pending = np.zeros(N, dtype=bool)
    resets = 0
    for t in range(STEPS):
        a = actions(t)
        obs, rew, term, trunc, info = venv.step(a)
        for i, env in enumerate(envs):
            if pending[i]:
                o, single_info = env.reset()
                r, te, tr = 0.0, False, False
                resets += 1
            else:
                o, r, te, tr, single_info = env.step(a[i])
            np.testing.assert_array_equal(obs[i], o, err_msg=f"step {t} env {i}")
            assert_same_info(info, i, single_info, (t, i))
            assert rew[i] == r and term[i] == te and trunc[i] == tr, (t, i)
            pending[i] = te or tr
    assert resets > N // 2, f"only {resets} resets exercised"


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_same_step_autoreset_matches_single_envs(threads):
    # the robot distribution too: per-episode draws of parameters, plates, noise and delay
    seeds = list(range(7, 7 + N))
    venv = gym.make_vec("ButterflyRoll-v0", num_envs=N, max_episode_steps=LIMIT, num_threads=threads,
                        autoreset_mode=AutoresetMode.SAME_STEP, domain_randomization="robot")
    obs, _ = venv.reset(seed=seeds)
    envs, single_obs = singles(seeds, domain_randomization="robot")
    np.testing.assert_array_equal(obs, single_obs)
    ended = 0
    for t in range(STEPS):
        a = actions(t)
        obs, rew, term, trunc, info = venv.step(a)
        for i, env in enumerate(envs):
            o, r, te, tr, single_info = env.step(a[i])
            assert rew[i] == r and term[i] == te and trunc[i] == tr, (t, i)
            assert info.get("_final_obs", np.zeros(N, bool))[i] == (te or tr)
            if te or tr:
                ended += 1
                np.testing.assert_array_equal(info["final_obs"][i], o)
                assert info["final_info"]["_mode"][i]
                assert_same_info(info["final_info"], i, single_info, ("final", t, i))
                o, single_info = env.reset()
            np.testing.assert_array_equal(obs[i], o, err_msg=f"step {t} env {i}")
            assert_same_info(info, i, single_info, (t, i))
    assert ended > N // 2


def test_vector_info_arrays_and_bad_actions():
    venv = gym.make_vec("ButterflyRoll-v0", num_envs=3)
    venv.reset(seed=0)
    _, _, _, _, info = venv.step(np.zeros((3, 1)))
    assert info["mode"].tolist() == [1, 1, 1] and info["_mode"].all()
    assert info["gap"].shape == (3,) and np.abs(info["gap"]).max() < 1e-12
    with pytest.raises(ValueError, match="action"):
        venv.step(np.zeros((2, 1)))
    with pytest.raises(ValueError, match="finite"):
        venv.step(np.full((3, 1), np.nan))
    with pytest.raises(ValueError, match="num_envs"):
        gym.make_vec("ButterflyRoll-v0", num_envs=0)


@pytest.mark.parametrize("raw", [False, True])
def test_native_batch_refuses_an_observation_buffer_of_the_wrong_length(raw):
    from butterfly_gym.envs.config import RollConfig

    batch = RollConfig(observation_mode="raw" if raw else "encoded").batch(2)
    dtype = np.float64 if raw else np.float32
    dim = 8 if raw else 13
    with pytest.raises(ValueError, match=f"obs: the buffer must have {dim} entries, got 3"):
        batch.reset(0, np.zeros(3, dtype), 1, None, None)
    obs = np.zeros(dim, dtype)
    batch.reset(0, obs, 1, None, None)
    assert np.all(np.isfinite(obs)) and np.any(obs != 0.0)


@pytest.mark.parametrize("threads", [1, 3])
def test_sb3_vecenv_matches_dummy_vecenv_over_single_envs(threads):
    from stable_baselines3.common.vec_env import DummyVecEnv

    native = ButterflyVecEnv(N, max_episode_steps=LIMIT, num_threads=threads)
    dummy = DummyVecEnv([lambda: gym.make("ButterflyRoll-v0", max_episode_steps=LIMIT) for _ in range(N)])
    native.seed(11)
    dummy.seed(11)
    np.testing.assert_array_equal(native.reset(), dummy.reset())
    ended = 0
    for t in range(STEPS):
        a = actions(t)
        (oa, ra, da, ia), (ob, rb, db, ib) = native.step(a), dummy.step(a)
        np.testing.assert_array_equal(oa, ob)
        np.testing.assert_array_equal(ra, rb)
        np.testing.assert_array_equal(da, db)
        for x, y in zip(ia, ib):
            assert x.keys() == y.keys()
            for k in y.keys() - {"terminal_observation", "TimeLimit.truncated"}:
                assert type(x[k]) is type(y[k]) and np.asarray(x[k]).tobytes() == np.asarray(y[k]).tobytes(), (t, k)
            if "terminal_observation" in y:
                ended += 1
                np.testing.assert_array_equal(x["terminal_observation"], y["terminal_observation"])
                assert x["TimeLimit.truncated"] == y["TimeLimit.truncated"]
    assert ended > N // 2


def test_works_under_subprocess_vector_envs():
    from stable_baselines3.common.vec_env import SubprocVecEnv

    # a spawned process has not imported butterfly_gym: the id names the module to import
    make = lambda: gym.make("butterfly_gym:ButterflyRoll-v0")  # noqa: E731
    sub = SubprocVecEnv([make, make], start_method="spawn")
    sub.seed(3)
    obs = sub.reset()
    assert obs.shape == (2, 13)
    sub.step(np.zeros((2, 1)))
    sub.close()
    asyn = gym.vector.AsyncVectorEnv([make, make], context="spawn")
    obs, _ = asyn.reset(seed=3)
    np.testing.assert_array_equal(obs[0], gym.make("ButterflyRoll-v0").reset(seed=3)[0])
    asyn.step(np.zeros((2, 1)))
    asyn.close()


def test_sb3_step_infos_behave_as_dicts_of_their_own_step():
    venv = ButterflyVecEnv(N, max_episode_steps=LIMIT)
    venv.seed(5)
    venv.reset()
    first = venv.step(actions(0))[3]
    kept = [info.copy() for info in first]
    for t in range(1, 4):
        venv.step(actions(t))
    for info, copy in zip(first, kept):
        assert type(copy) is dict and len(info) == len(copy) and list(info) == list(copy)
        assert all(np.asarray(info[k]).tobytes() == np.asarray(copy[k]).tobytes() for k in copy)  # values of their own step
    info = first[0]
    info["episode"] = {"r": 1.0}
    assert info["episode"] == {"r": 1.0} and "episode" in info.copy() and len(info) == len(kept[0]) + 1
    del info["laps"]
    assert "laps" not in info and "laps" not in info.copy() and len(info) == len(kept[0])
    with pytest.raises(KeyError):
        del info["laps"]
    assert info.get("laps") is None and first[1]["laps"] == kept[1]["laps"]
