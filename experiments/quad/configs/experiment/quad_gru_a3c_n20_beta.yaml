# @package _global_
# quad_gru_a3c_n20 (top level only, no curriculum) with the Beta policy of
# quad_gru_a3c_cl_n20_beta. Why: the Beta removed the minimum-speed collapse that took 2 of
# 3 quad_gru_a3c_n20 seeds, and without a curriculum all 5,000 episodes are level-4
# episodes; the pair (_cl_n20_beta, _n20_beta) separates the curriculum's effect from the
# collapse's.
defaults:
  - quad_gru_a3c_n20
name: quad_gru_a3c_n20_beta
agent:
  model:
    distribution: beta
