# @package _global_
# GRU-A3C on level 4, no curriculum; movers kept.
# Produced: results/quad_top_level/quad_gru_a3c_n20_f4_mreg_n10_ln__seed*.json
name: quad/gru_a3c
defaults:
  - override /env: quad
  - override /agent: gru_a3c
  - override /wrappers: none
  - override /callbacks: default
env:
  kwargs:
    depth_frames: 4
agent:
  model:
    n_steps: 10
    learning_rate: 0.0002
    lr_schedule: linear
    layer_norm: true
    mean_reg: 0.001
