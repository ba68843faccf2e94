defaults:  # typed by navzoo.zoo.schema
  - /schema/agent/sb3@_here_
  - _self_
name: a2c
total_timesteps: 500000
action_noise_sigma: 0.0
model:
  _target_: stable_baselines3.A2C
  policy: MlpPolicy
  learning_rate: 0.0007
  n_steps: 5
  gamma: 0.99
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [256, 256]
