# @package _global_
# sb3-contrib RecurrentPPO (LSTM) on the top level: the same episode budget as GRU-A3C.
# n_epochs 2 and a dense critic (enable_critic_lstm: false; the actor keeps its LSTM) make a
# 5,000-episode seed fit a session on this CPU: 88 env steps/s against 44-51 with 4 epochs
# and a critic LSTM (1,024 timed steps on level 4, one torch thread, machine idle).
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
    n_epochs: 2
    policy_kwargs:
      lstm_hidden_size: 256
      enable_critic_lstm: false
  evaluation:
    level: 4
    episodes: 50
    milestones: [1000, 2000, 3000, 4000, 5000]
callbacks:
  eval_freq: 50000
  n_eval_episodes: 10
