# @package _global_
# quad_a3c with 20-step rollouts and lr 2e-4 (paper: n = 5, lr 1e-4). On our two cores the
# 4x fewer optimiser steps per env step give ~3x the steps/s, so the episode budget costs
# a third of the time; on level 4 it also learned faster (runs/quad_gru_a3c_cl_n20, seed 0).
defaults:
  - quad_a3c
name: quad_a3c_n20
agent:
  model:
    n_steps: 20
    learning_rate: 0.0002
