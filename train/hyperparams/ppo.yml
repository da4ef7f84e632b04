# rl-zoo3 hyperparameters of the PPO baseline (same as train/configs/ppo_default.yaml). Run:
#   python -m rl_zoo3.train --algo ppo --env ButterflyRoll-v0 --gym-packages butterfly_gym \
#       --conf-file train/hyperparams/ppo.yml --env-kwargs reset_rate:2.0
# (rl-zoo3 takes env arguments on the command line, not in this file)
ButterflyRoll-v0:
  n_envs: 16
  n_timesteps: !!float 3e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'gamma': 0.999}"
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.999
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
