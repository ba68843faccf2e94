# @package _global_
# GRU-A3C + curriculum with the paper's own hyper-parameters.
# Produced: results/quad_top_level/quad_gru_a3c_cl__seed*.json
name: quad/paper_gru_a3c_cl
defaults:
  - override /env: quad
  - override /agent: gru_a3c
  - override /wrappers: none
  - override /callbacks: default
env:
  kwargs:
    level: 1
agent:
  curriculum:
    levels: [1, 2, 3, 4]
    promote: 0.75
    demote: null
    window: 100
