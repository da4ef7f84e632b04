checkpoint_every_steps: 250000
curriculum:
  start: 0.0
  step: 0.1
  threshold: 0.8
  window: 64
env:
  action_history: 3
  frame_stack: 1
  kwargs:
    domain_randomization: robot
    flight_cost: 0.2
    robot_ranges:
      frame_inertia:
      - 0.00065
      - 0.0019
      friction_kinetic:
      - 0.17
      - 1.0
      friction_static:
      - 0.17
      - 1.0
      latency:
      - 0
      - 3
    slip_cost: 0.2
    target_speed: 6.0
  max_episode_steps: 2000
  num_envs: 16
eval:
  episodes: 16
  every_steps: 100000
  kwargs:
    domain_randomization: robot
    target_speed: 6.0
  seed: 10000
normalize:
  gamma: 0.99
  obs: true
  reward: true
output: runs/ppo_default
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
total_timesteps: 4000000
