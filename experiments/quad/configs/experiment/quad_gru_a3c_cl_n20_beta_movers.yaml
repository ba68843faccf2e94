# @package _global_
# Privileged upper bound, not the paper's agent: quad_gru_a3c_cl_n20_beta with the 3 nearest
# movers in the state (observe_movers: 3). Why: _n20_movers (Gaussian) seed 0 fell into the
# Gaussian's minimum-speed collapse on level 4 (training success 0.00-0.02 over its first
# 1,300 level-4 episodes, 0.00 at the 3,000 milestone), which says nothing about the
# movers; none of the 5 _n20_beta and _n20_beta_w4 seeds stayed in that collapse.
defaults:
  - quad_gru_a3c_cl_n20_beta
name: quad_gru_a3c_cl_n20_beta_movers
env:
  kwargs:
    observe_movers: 3
