# @package _global_
# sb3-contrib RecurrentPPO (LSTM) on the top level: the same episode budget as GRU-A3C
name: quad_recurrent_ppo
defaults:
  - override /env: quad
  - override /agent: recurrent_ppo
agent:
  total_timesteps: 10000000   # a cap; the episode budget below ends the run
  total_episodes: 5000
  model:
    policy: MultiInputLstmPolicy
    n_steps: 128
    batch_size: 128
    n_epochs: 4
    policy_kwargs:
      lstm_hidden_size: 256
  evaluation:
    level: 4
    episodes: 50
    milestones: [1000, 2000, 3000, 4000, 5000]
callbacks:
  eval_freq: 50000
  n_eval_episodes: 10
