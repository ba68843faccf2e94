# @package _global_
# SB3 A2C on level 4 (a synchronous baseline), 5,000 episodes.
# Produced: results/quad_top_level/quad_a2c__seed*.json
name: quad/a2c
defaults:
  - override /env: quad
  - override /agent: a2c
  - override /wrappers: none
  - override /callbacks: default
agent:
  total_timesteps: 10000000
  model:
    policy: MultiInputPolicy
    ent_coef: 0.001
  total_episodes: 5000
  evaluation:
    level: 4
    episodes: 50
    milestones: [1000, 2000, 3000, 4000, 5000]
callbacks:
  eval_freq: 50000
  n_eval_episodes: 10
