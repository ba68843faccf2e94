# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln with the paper's 5-step rollouts instead of 10. Why:
# going from 20 to 10 steps (twice the optimiser steps per episode, same lr schedule)
# moved the pooled level-4 figure at 5,000 episodes from 0.53 (_f4_mreg, 3 seeds) to
# 0.56 (_n10, 4 seeds), and with LayerNorm to 0.66 (_n10_ln, 5 seeds); the remaining
# level-4 failures are mostly movers in view, which the policy learns slowly, so the
# level-4 phase may still be short of updates. The paper's n = 5 at its lr 1e-4
# (constant, no LayerNorm, one depth image) scored 0.00; this keeps lr 2e-4 annealed
# linearly to 0 and everything else of _n10_ln. Set before the run, not tuned.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln
name: quad_gru_a3c_cl_n20_f4_mreg_n5_ln
agent:
  model:
    n_steps: 5
