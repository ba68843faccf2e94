# @package _global_
# A3C with the paper's own hyper-parameters (5-step returns, constant learning rate), level 4.
# Produced: results/quad_top_level/quad_a3c__seed*.json
name: quad/paper_a3c
defaults:
  - override /env: quad
  - override /agent: a3c
  - override /wrappers: none
  - override /callbacks: default
