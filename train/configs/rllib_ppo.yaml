# RLlib PPO on ButterflyRoll-v0 (the default task): python train/rllib_ppo.py
# Each env runner steps one native batch of envs_per_runner episodes through the env's
# vector_entry_point (RLlib's gym_env_vectorize_mode "vector_entry_point").
env:
  kwargs: {}
env_runners: 2
envs_per_runner: 8
iterations: 250
seed: 0
ppo:
  train_batch_size_per_learner: 4096
  minibatch_size: 256
  num_epochs: 10
  lr: 3.0e-4
  gamma: 0.99
  lambda_: 0.95
  clip_param: 0.2
  entropy_coeff: 0.0
  vf_loss_coeff: 0.5
  vf_clip_param: 1.0e+6
  model: {fcnet_hiddens: [64, 64], fcnet_activation: tanh}
checkpoint_every: 50
eval: {episodes: 100, validation_episodes: 50}
output: runs/rllib_ppo
