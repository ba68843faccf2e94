# @package _global_
# gravity CNN, MLE head trained faithfully (mean by MSE, covariance by NLL on detached features).
# Produced: results/attitude_static.json ([faithful] rows) and results/attitude_flight.json (Gyro+MLE rows)
name: attitude/gravity_mle_faithful
defaults:
  - override /env: gravity
  - override /agent: gravity_cnn
  - override /wrappers: none
  - override /callbacks: default
agent:
  model:
    faithful: true
