# @package _global_
# Gravity CNN regression baseline (3 outputs, MSE) on the same data and budget as gravity_mle
name: gravity_regression
defaults:
  - override /env: gravity
  - override /agent: gravity_cnn
agent:
  model:
    head: regression
