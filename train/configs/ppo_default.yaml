# PPO baseline on ButterflyRoll-v0 (defaults of the env). Run: python train/ppo.py
env:
  num_envs: 16
  max_episode_steps: 2000
  # ButterflyRoll-v0 arguments for training: episodes start with the ball rolling (up to
  # 2 rad/s) so that rolling is seen early; train/evaluate.py measures on the default env
  kwargs: {reset_rate: 2.0}
seed: 1
total_timesteps: 3000000
normalize: {obs: true, reward: true, gamma: 0.999}
ppo:
  policy: MlpPolicy
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  learning_rate: 3.0e-4
  # a 10 s horizon: with shorter ones throwing the ball forward and dropping it pays more
  gamma: 0.999
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
eval: {every_steps: 100000, episodes: 10, seed: 10000}
checkpoint_every_steps: 500000
output: runs/ppo_default
