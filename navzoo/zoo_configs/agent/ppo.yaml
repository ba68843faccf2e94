defaults:  # typed by navzoo.zoo.schema
  - /schema/agent/sb3@_here_
  - _self_
name: ppo
total_timesteps: 500000
action_noise_sigma: 0.0
model:
  _target_: stable_baselines3.PPO
  policy: MlpPolicy
  learning_rate: 0.0003
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [256, 256]
