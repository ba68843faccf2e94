# @package _global_
# A3C (feed-forward) on QuadDepthAvoid-v1 level 4, no curriculum; the movers of our level 4 kept.
# Produced: results/quad_top_level/quad_a3c_n20_f4_mreg_n10_ln__seed*.json
name: quad/a3c
defaults:
  - override /env: quad
  - override /agent: a3c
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
