# @package _global_
# A3C on level 4 without the movers (the paper's kind of world), no curriculum.
# Produced: results/quad_top_level/quad_a3c_n20_f4_mreg_n10_ln_static__seed*.json
name: quad/a3c_no_movers
defaults:
  - override /env: quad
  - override /agent: a3c
  - override /wrappers: none
  - override /callbacks: default
env:
  kwargs:
    depth_frames: 4
    movers: false
agent:
  model:
    n_steps: 10
    learning_rate: 0.0002
    lr_schedule: linear
    layer_norm: true
    weight_averaging: 0.995
    mean_reg: 0.001
