# @package _global_
# quad_gru_a3c_cl with 20-step rollouts and lr 2e-4 annealed linearly to 0 (paper: n = 5,
# lr 1e-4 constant). On two cores 4x fewer optimiser steps per env step give ~3x the
# steps/s; with a constant 2e-4 the first GRU-A3C+CL seed learned level 4 faster (0.48 at
# 4,000 episodes) but collapsed to 0.00 by 5,000, hence the annealing.
defaults:
  - quad_gru_a3c_cl
name: quad_gru_a3c_cl_n20
agent:
  model:
    n_steps: 20
    learning_rate: 0.0002
    lr_schedule: linear
