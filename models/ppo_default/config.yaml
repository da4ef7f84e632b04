checkpoint_every_steps: 500000
env:
  kwargs:
    reset_rate: 2.0
  max_episode_steps: 2000
  num_envs: 16
eval:
  episodes: 10
  every_steps: 100000
  seed: 10000
normalize:
  gamma: 0.999
  obs: true
  reward: true
output: runs/ppo_default
ppo:
  batch_size: 1024
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.999
  learning_rate: 0.0003
  n_epochs: 10
  n_steps: 256
  policy: MlpPolicy
  policy_kwargs:
    log_std_init: -1.0
    net_arch:
    - 64
    - 64
seed: 0
total_timesteps: 3000000
