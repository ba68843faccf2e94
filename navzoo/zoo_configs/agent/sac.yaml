defaults:  # typed by navzoo.zoo.schema
  - /schema/agent/sb3@_here_
  - _self_
name: sac
total_timesteps: 200000
action_noise_sigma: 0.0
model:
  _target_: stable_baselines3.SAC
  policy: MlpPolicy
  learning_rate: 0.0003
  buffer_size: 300000
  learning_starts: 2000
  batch_size: 256
  gamma: 0.99
  train_freq: 1
  gradient_steps: 2
  policy_kwargs:
    net_arch: [256, 256]
