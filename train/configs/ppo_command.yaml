# PPO on a commanded pace (issue: one policy for any pace from 1.5 to 6 rad/s, both directions,
# following a change of command): python train/ppo.py --config train/configs/ppo_command.yaml
# Each episode draws a commanded speed in [1.5, 6] rad/s and a direction, and again every 5 s;
# the observation ends with the command (command / 5), the reward tracks it. The default robot
# first (no distribution): whether the skill learns at all.
env:
  num_envs: 16
  frame_stack: 1
  action_history: 3
  kwargs:
    command_speeds: [1.5, 6.0]
    command_period: 5.0
    direction: both
    slip_cost: 0.2
    flight_cost: 0.2
seed: 1
total_timesteps: 4000000
normalize: {obs: true, reward: true, gamma: 0.99}
torch_threads: 1
ppo:
  policy: MlpPolicy
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  learning_rate: 3.0e-4
  anneal_lr: true
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.03
  policy_kwargs: {net_arch: [64, 64], log_std_init: 0.0}
eval: {every_steps: 200000, episodes: 16, seed: 10000, kwargs: {command_speeds: [1.5, 6.0], command_period: 5.0, direction: both}}
checkpoint_every_steps: 500000
output: runs/ppo_command
