# PPO at the real robot's pace on what it measures (issue: a learned policy at the real robot's
# pace on the sensor observation): python train/ppo.py --config train/configs/ppo_real_pace.yaml
# The calibrated robot (ntnu-2021) and its distribution; the encoder and camera observation,
# four steps stacked (it shows no rates); a commanded pace of 2.0-2.4 rad/s (half lap 1.3-1.6 s)
# forward, its tracking reward scaled as every command's; torque, slip and flight cost more than
# in the default recipe (the goals: mean |u| <= 0.03 N m, no flight, <= 2% of the time slipping).
env:
  num_envs: 16
  frame_stack: 4
  action_history: 0
  kwargs:
    observation_mode: sensors
    robot: ntnu-2021
    domain_randomization: robot
    command_speeds: [2.0, 2.4]
    torque_cost: 0.1
    slip_cost: 0.5
    flight_cost: 0.5
seed: 1
total_timesteps: 8000000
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
  ent_coef: 0.01
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
eval: {every_steps: 200000, episodes: 16, seed: 10000, kwargs: {observation_mode: sensors, robot: ntnu-2021, domain_randomization: robot, command_speeds: [2.0, 2.4], torque_cost: 0.1, slip_cost: 0.5, flight_cost: 0.5}}
checkpoint_every_steps: 500000
output: runs/ppo_real_pace
