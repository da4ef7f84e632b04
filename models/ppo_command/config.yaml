checkpoint_every_steps: 500000
env:
  action_history: 3
  frame_stack: 1
  kwargs:
    command_period: 5.0
    command_speeds:
    - 1.5
    - 6.0
    direction: both
    flight_cost: 0.2
    slip_cost: 0.2
  max_episode_steps: 2000
  mirror: true
  num_envs: 16
eval:
  episodes: 16
  every_steps: 200000
  kwargs:
    command_period: 5.0
    command_speeds:
    - 1.5
    - 6.0
    direction: both
  seed: 10000
normalize:
  gamma: 0.99
  obs: true
  reward: true
output: runs/ppo_command_mirror
ppo:
  anneal_lr: true
  batch_size: 256
  clip_range: 0.2
  ent_coef: 0.03
  gae_lambda: 0.95
  gamma: 0.99
  learning_rate: 0.0003
  n_epochs: 10
  n_steps: 128
  policy: MlpPolicy
  policy_kwargs:
    log_std_init: 0.0
    net_arch:
    - 64
    - 64
seed: 1
torch_threads: 1
total_timesteps: 8000000
