# @package _global_
# GRU-A3C with the paper's own hyper-parameters, level 4.
# Produced: results/quad_top_level/quad_gru_a3c__seed*.json
name: quad/paper_gru_a3c
defaults:
  - override /env: quad
  - override /agent: gru_a3c
  - override /wrappers: none
  - override /callbacks: default
