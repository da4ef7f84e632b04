# PPO baseline on ButterflyRoll-v0, trained for the robot: python train/ppo.py
# Training episodes draw the robot distribution (domain_randomization: robot) with the frame
# inertia, friction and sensing delay a little wider than the documented ranges (training harder
# than the test), widened from the nominal robot by the curriculum as training episodes succeed.
# Reward: progress towards a target speed of 6 rad/s, a cost on steps ending slipping (0.2, which
# keeps the gait rolling at the physics corners) or in flight; an entropy bonus keeps the policy
# exploring until it rolls; the last 3 actions in the observation tell the policy what the sensing
# delay (up to 3 steps in training) still hides. 4M steps: at 2.5M one seed of five was still
# below 90% under the robot distribution. Validation (the
# training-time evaluation) is on the documented robot distribution; train/evaluate.py tests on
# the default env and its corners.
env:
  num_envs: 16
  frame_stack: 1
  action_history: 3
  kwargs:
    domain_randomization: robot
    robot_ranges: {frame_inertia: [6.5e-4, 1.9e-3], friction_static: [0.17, 1.0], friction_kinetic: [0.17, 1.0], latency: [0, 3]}
    target_speed: 6.0
    slip_cost: 0.2
    flight_cost: 0.2
seed: 1
total_timesteps: 4000000
normalize: {obs: true, reward: true, gamma: 0.99}
torch_threads: 1
curriculum: {start: 0.0, step: 0.1, threshold: 0.8, window: 64}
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
eval: {every_steps: 100000, episodes: 16, seed: 10000, kwargs: {domain_randomization: robot, target_speed: 6.0}}
checkpoint_every_steps: 250000
output: runs/ppo_default
