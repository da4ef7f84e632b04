# The fast path (docs/fast_training.md): the baseline's recipe (ppo_default.yaml: env, reward,
# curriculum, normalization, action history) trained with sbx, SB3's JAX sibling, on 256 envs of
# one native batch: 32 steps per env and rollout (8,192 samples), minibatches of 1,024, 5 epochs,
# learning rate 1e-3 (annealed), orthogonal initialization as SB3 does by default (sbx's default
# does not, and does not learn here). Its training friction is drawn low (static 0.17-0.6,
# kinetic 0.17-0.5, where the baseline draws up to 1.0): the policies that trained on the whole
# range failed at the low-friction corners with a 2-step delay, and a gait that holds at low
# friction holds at high friction too. Chosen on validation seeds (time to target, corners).
# python train/ppo.py --config train/configs/ppo_fast.yaml [--target-every 250000 [--keep-training]]
library: sbx
env:
  num_envs: 256
  frame_stack: 1
  action_history: 3
  kwargs:
    domain_randomization: robot
    robot_ranges: {frame_inertia: [6.5e-4, 1.9e-3], friction_static: [0.17, 0.6], friction_kinetic: [0.17, 0.5], latency: [0, 3]}
    target_speed: 6.0
    slip_cost: 0.2
    flight_cost: 0.2
seed: 1
total_timesteps: 6000000
normalize: {obs: true, reward: true, gamma: 0.99}
torch_threads: 1
curriculum: {start: 0.0, step: 0.1, threshold: 0.8, window: 64}
ppo:
  policy: MlpPolicy
  n_steps: 32
  batch_size: 1024
  n_epochs: 5
  learning_rate: 1.0e-3
  anneal_lr: true
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.03
  policy_kwargs: {net_arch: [64, 64], log_std_init: 0.0, ortho_init: true}
eval: {every_steps: 500000, episodes: 16, seed: 10000, kwargs: {domain_randomization: robot, target_speed: 6.0}}
checkpoint_every_steps: 500000
output: runs/ppo_fast
