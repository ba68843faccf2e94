# @package _global_
# gravity CNN with a plain regression head (the paper's 'regression' row).
# Produced: results/attitude_static.json (Regression rows) and results/attitude_flight.json (Gyro+Regression)
name: attitude/gravity_regression
defaults:
  - override /env: gravity
  - override /agent: gravity_cnn
  - override /wrappers: none
  - override /callbacks: default
agent:
  model:
    head: regression
