dagger:
  batch_size: 2048
  beta: 0.0
  epochs: 5
  first_epochs: 10
  first_steps: 3000
  iterations: 30
  learning_rate: 0.0005
  max_samples: 2000000
  net_arch:
  - 256
  - 256
  steps_per_iteration: 1000
env:
  action_history: 0
  collect_episode_steps: 300
  frame_stack: 12
  kwargs:
    command_speeds:
    - 2.0
    - 2.4
    domain_randomization: robot
    flight_cost: 0.5
    observation_mode: sensors
    robot: ntnu-2021
    slip_cost: 0.5
    torque_cost: 0.1
  num_envs: 64
  robot_ranges:
    camera_latency:
    - 0.5
    - 2.0
  teacher_latency: 3
eval:
  episodes: 64
  seed: 10000
output: runs/dagger_real_pace
seed: 1
teacher: models/ppo_real_pace_state
torch_threads: 1
