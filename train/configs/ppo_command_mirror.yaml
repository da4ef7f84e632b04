# PPO on a commanded pace, mirrored (docs/training.md): every backward command's observation is
# mirrored and its action mirrored back (butterfly_gym.mirror, VecMirror), so that the policy
# learns forward paces only; otherwise the commanded-pace recipe (ppo_command.yaml), 8M steps.
# python train/ppo.py --config train/configs/ppo_command_mirror.yaml
env:
  num_envs: 16
  frame_stack: 1
  action_history: 3
  mirror: true
  kwargs:
    command_speeds: [1.5, 6.0]
    command_period: 5.0
    direction: both
    slip_cost: 0.2
    flight_cost: 0.2
seed: 1
total_timesteps: 8000000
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
output: runs/ppo_command_mirror
