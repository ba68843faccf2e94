# @package _global_
# quad_gru_a3c_cl_n20 with gamma 0.995 instead of the paper's 0.99. Why: every inspected
# collapse is a minimum-speed policy (forward action -0.89 to -0.95 on level-4 courses)
# that ends in a time-out or is hit; at gamma 0.99 a -200 time-out 150 steps away costs
# 200 * 0.99^150 = 44 now, while a crash 40 steps away costs 134, so a policy that still
# crashes half the time is better off dawdling. At 0.995 the same time-out costs 94.
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_g995
agent:
  model:
    gamma: 0.995
