# @package _global_
# GRU-A3C on the top level of QuadDepthAvoid-v0, no curriculum
name: quad_gru_a3c
defaults:
  - override /env: quad
  - override /agent: gru_a3c
