checkpoint_every_steps: 2000000
curriculum:
  start: 0.0
  step: 0.1
  threshold: 0.8
  window: 64
env:
  action_history: 3
  frame_stack: 1
  kwargs:
    command_period: 2.5
    command_speeds:
    - 1.2
    - 6.6
    direction: both
    domain_randomization: robot
    flight_cost: 0.5
    robot: ntnu-2021
    slip_cost: 0.5
    torque_cost: 0.1
  mirror: true
  num_envs: 256
eval:
  episodes: 16
  every_steps: 2000000
  kwargs:
    command_period: 2.5
    command_speeds:
    - 1.2
    - 6.6
    direction: both
    domain_randomization: robot
    robot: ntnu-2021
  seed: 10000
library: sbx
normalize:
  gamma: 0.99
  obs: true
  reward: true
output: runs/ppo_real_command
ppo:
  anneal_lr: true
  batch_size: 1024
  clip_range: 0.2
  ent_coef: 0.03
  gae_lambda: 0.95
  gamma: 0.99
  learning_rate: 0.001
  n_epochs: 5
  n_steps: 32
  policy: MlpPolicy
  policy_kwargs:
    log_std_init: 0.0
    net_arch:
    - 64
    - 64
    ortho_init: true
seed: 1
torch_threads: 1
total_timesteps: 32000000
