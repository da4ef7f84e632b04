"""Benchmarks of ButterflyRoll-v0 and its physics against peers, all in one run.

``python -m butterfly_gym.bench [--seconds S] [--sections step,single,vector,physics,ppo] [--json F]``
prints markdown tables with ratios and writes the numbers as JSON (default bench.json):

- step: the physics of one 10 ms control step in three regimes (rolling, a policy's recorded
  torques, random torques), timed in Rust as criterion times them (:mod:`butterfly_gym.bench.step`);
- single: steps per second through ``gymnasium.make`` against CartPole-v1, Pendulum-v1 and
  MuJoCo's InvertedPendulum-v5 (:mod:`butterfly_gym.bench.envs`);
- vector: ``make_vec`` at N = 16, 256, 1024 against Gymnasium's numpy CartPole vector env and
  SyncVectorEnv over our single env;
- physics: the same scenarios in our simulator and in MuJoCo (:mod:`butterfly_gym.bench.physics`);
- ppo: SB3 PPO end to end against a zero-cost env (:mod:`butterfly_gym.bench.ppo`).

MuJoCo's cases need ``pip install "butterfly-gym[bench]"`` (mujoco); without it they are skipped.
"""
