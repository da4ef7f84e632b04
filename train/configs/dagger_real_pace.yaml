# A student on the sensors taught by the exact-state real-pace policy (DAgger; docs/sensors.md):
# python train/dagger.py --config train/configs/dagger_real_pace.yaml
# The env is the teacher's (ntnu-2021 and its distribution, a commanded 2.0-2.4 rad/s) on the
# sensor observation, 12 steps stacked; collected episodes end after 300 steps (more launches
# from rest) and draw the camera's latency from 0.5 to 2 times the nominal 27 ms (the
# distribution: 0.5-1.5, so that its late end is inside what the student is shown); the teacher
# reads the state 3 steps late (about as late as the camera shows the ball) and without noise.
# The first iteration: 3,000 steps of the teacher in each of 64 envs, fitted 10 epochs; then the
# student's own rollouts (beta 0), 1,000 steps each, 5 epochs; 30 iterations, each judged on 64
# validation episodes (the last of the best is kept; 92 min here with three other trainings
# beside it).
teacher: models/ppo_real_pace_state
env: {num_envs: 64, frame_stack: 12, collect_episode_steps: 300, teacher_latency: 3, robot_ranges: {camera_latency: [0.5, 2.0]}}
seed: 1
torch_threads: 1
dagger: {iterations: 30, first_steps: 3000, first_epochs: 10, steps_per_iteration: 1000, beta: 0.0, epochs: 5,
         batch_size: 2048, learning_rate: 5.0e-4, net_arch: [256, 256], max_samples: 2000000}
eval: {episodes: 64, seed: 10000}
output: runs/dagger_real_pace
