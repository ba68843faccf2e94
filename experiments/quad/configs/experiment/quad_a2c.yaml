# @package _global_
# SB3 A2C (synchronous advantage actor-critic, n_steps 5) on the top level: the same episode budget as GRU-A3C
name: quad_a2c
defaults:
  - override /env: quad
  - override /agent: a2c
agent:
  total_timesteps: 10000000   # a cap; the episode budget below ends the run
  total_episodes: 5000
  model:
    policy: MultiInputPolicy
    ent_coef: 0.001         # as GRU-A3C; 0.01 on normalised rewards drove the std to 3.6 (actions are clipped to [-1, 1]) in 600 episodes
  evaluation:
    level: 4
    episodes: 50
    milestones: [1000, 2000, 3000, 4000, 5000]
callbacks:
  eval_freq: 50000
  n_eval_episodes: 10
