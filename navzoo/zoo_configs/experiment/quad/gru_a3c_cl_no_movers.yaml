# @package _global_
# GRU-A3C + curriculum without the movers: the paper's headline row on its kind of world.
# Produced: results/quad_top_level/quad_gru_a3c_cl_n20_f4_mreg_n10_ln_static__seed*.json
name: quad/gru_a3c_cl_no_movers
defaults:
  - override /env: quad
  - override /agent: gru_a3c
  - override /wrappers: none
  - override /callbacks: default
env:
  kwargs:
    level: 1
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
  curriculum:
    levels: [1, 2, 3, 4]
    promote: 0.75
    demote: null
    window: 100
