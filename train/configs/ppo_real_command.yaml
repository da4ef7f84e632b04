# One policy for any commanded pace on the calibrated robot (docs/training.md): the fast path's
# settings (ppo_real_pace_state.yaml: sbx, 256 envs, 32 steps, minibatch 1,024, 5 epochs, the
# costs on torque, slip and flight) on ntnu-2021 and its distribution, a commanded 1.2-6.6 rad/s in
# either direction drawn again every 2.5 s (beyond the goal's 1.5-6 at both ends: near the top of
# its range a policy runs slow, near the bottom fast), every backward command mirrored (VecMirror)
# so that the policy learns forward paces only; the encoded state (with the distribution's noise
# and delay).
# python train/ppo.py --config train/configs/ppo_real_command.yaml
library: sbx
env:
  num_envs: 256
  frame_stack: 1
  action_history: 3
  mirror: true
  kwargs:
    robot: ntnu-2021
    domain_randomization: robot
    command_speeds: [1.2, 6.6]
    command_period: 2.5
    direction: both
    torque_cost: 0.1
    slip_cost: 0.5
    flight_cost: 0.5
seed: 1
total_timesteps: 32000000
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
eval: {every_steps: 2000000, episodes: 16, seed: 10000,
       kwargs: {robot: ntnu-2021, domain_randomization: robot, command_speeds: [1.2, 6.6], command_period: 2.5, direction: both}}
checkpoint_every_steps: 2000000
output: runs/ppo_real_command
