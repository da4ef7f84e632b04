# rl-zoo3 hyperparameters of the PPO baseline (the PPO settings of train/configs/ppo_default.yaml;
# the curriculum over the robot distribution is train/ppo.py's own). Run:
#   python -m rl_zoo3.train --algo ppo --env ButterflyRoll-v0 --gym-packages butterfly_gym \
#       --conf-file train/hyperparams/ppo.yml --env-kwargs target_speed:6.0 slip_cost:0.2 flight_cost:0.2 \
#       domain_randomization:"'robot'" robot_ranges:"{'frame_inertia': (6.5e-4, 1.9e-3), 'friction_static': (0.17, 1.0), 'friction_kinetic': (0.17, 1.0), 'latency': (0, 3)}"
# (rl-zoo3 takes env arguments on the command line, not in this file)
ButterflyRoll-v0:
  n_envs: 16
  n_timesteps: !!float 4e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'gamma': 0.99}"
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  learning_rate: lin_3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.03
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=0.0)"
  # the last 3 actions in the observation (env.action_history)
  vec_env_wrapper:
    - butterfly_gym.sb3.VecActionHistory:
        length: 3
