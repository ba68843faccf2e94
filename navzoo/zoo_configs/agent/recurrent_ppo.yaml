# sb3-contrib RecurrentPPO (LSTM policy)
defaults:  # typed by navzoo.zoo.schema
  - /schema/agent/sb3@_here_
  - _self_
name: recurrent_ppo
total_timesteps: 500000
action_noise_sigma: 0.0
model:
  _target_: sb3_contrib.RecurrentPPO
  policy: MlpLstmPolicy
  learning_rate: 0.0003
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  policy_kwargs:
    lstm_hidden_size: 128
