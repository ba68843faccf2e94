# @package _global_
# A3C (no GRU) on the top level of QuadDepthAvoid-v0, no curriculum
name: quad_a3c
defaults:
  - override /env: quad
  - override /agent: a3c
