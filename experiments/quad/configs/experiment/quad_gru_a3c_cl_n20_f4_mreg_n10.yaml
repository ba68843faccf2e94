# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg with 10-step rollouts instead of 20 (paper: 5), so the
# shared model gets twice the optimiser steps per episode at the same learning-rate
# schedule (2e-4 annealed linearly to 0). Why: the budget is counted in episodes, and on
# level 4 the curriculum runs' training success climbs by about 0.1 per 500-1,000
# episodes (_f4_mreg seeds 0-2: 0.3 -> 0.5 over 1,500-2,900 level-4 episodes), while the
# one no-curriculum n = 20 seed that kept learning on level 4 for all 5,000 episodes
# reached 0.68; so the level-4 phase looks short of updates. The value 10 was set before
# the run, halfway to the paper's 5 (whose n = 5 runs at lr 1e-4 scored 0.00).
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg
name: quad_gru_a3c_cl_n20_f4_mreg_n10
agent:
  model:
    n_steps: 10
