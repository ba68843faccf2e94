# @package _global_
# sb3-contrib RecurrentPPO (LSTM) on level 4, 5,000 episodes.
# Produced: results/quad_top_level/quad_recurrent_ppo__seed*.json
name: quad/recurrent_ppo
defaults:
  - override /env: quad
  - override /agent: recurrent_ppo
  - override /wrappers: none
  - override /callbacks: default
agent:
  total_timesteps: 10000000
  model:
    policy: MultiInputLstmPolicy
    batch_size: 128
    n_epochs: 2
    policy_kwargs:
      lstm_hidden_size: 256
      enable_critic_lstm: false
  total_episodes: 5000
  evaluation:
    level: 4
    episodes: 50
    milestones: [1000, 2000, 3000, 4000, 5000]
callbacks:
  eval_freq: 50000
  n_eval_episodes: 10
