# @package _global_
# Gravity CNN with the MLE head (mean + covariance) on GravityFromImage-v0 static frames
name: gravity_mle
defaults:
  - override /env: gravity
  - override /agent: gravity_cnn
agent:
  model:
    head: mle
