# stable-baselines3 TD3 (the paper's algorithm; actor and critic lr 1e-3)
defaults:  # typed by navzoo.zoo.schema
  - /schema/agent/sb3@_here_
  - _self_
name: td3
total_timesteps: 200000
action_noise_sigma: 0.1
model:
  _target_: stable_baselines3.TD3
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 300000
  learning_starts: 2000
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 2
  policy_delay: 2
  policy_kwargs:
    net_arch: [256, 256]
