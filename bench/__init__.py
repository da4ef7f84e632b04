"""Benchmarks of ButterflyRoll-v0 and its physics against peers, all in one run.

``python -m bench [--seconds S] [--sections step,single,vector,physics,ppo] [--json F]``, from the
repository's root (the benchmarks read its training configs and recorded runs and are not part of
the installed package), prints markdown tables with ratios and writes the numbers as JSON (default bench.json):

- step: the physics of one 10 ms control step in three regimes (rolling, a policy's recorded
  torques, random torques), timed in Rust as criterion times them (:mod:`bench.step`);
- single: steps per second through ``gymnasium.make`` against CartPole-v1, Pendulum-v1 and
  MuJoCo's InvertedPendulum-v5 (:mod:`bench.envs`);
- vector: ``make_vec`` at N = 16, 256, 1024 against Gymnasium's numpy CartPole vector env and
  SyncVectorEnv over our single env;
- physics: the same scenarios in our simulator and in MuJoCo (:mod:`bench.physics`);
- ppo: SB3 PPO end to end against a zero-cost env (:mod:`bench.ppo`).

MuJoCo's cases need ``pip install -e ".[bench]"`` (mujoco); without it they are skipped.
"""
