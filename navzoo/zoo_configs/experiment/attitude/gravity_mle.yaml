# @package _global_
# gravity CNN with the MLE head (mean + covariance, plain NLL) on GravityFromImage-v0 static frames.
# Produced: results/attitude_static.json (rows without a bracket)
name: attitude/gravity_mle
defaults:
  - override /env: gravity
  - override /agent: gravity_cnn
  - override /wrappers: none
  - override /callbacks: default
