# @package _global_
# GRU-A3C with the level curriculum: starts at level 1, promoted at 75 % success over 100 episodes
name: quad_gru_a3c_cl
defaults:
  - override /env: quad
  - override /agent: gru_a3c
env:
  kwargs:
    level: 1
agent:
  curriculum:
    levels: [1, 2, 3, 4]
    promote: 0.75
    demote: null
    window: 100
