# @package _global_
# quad_gru_a3c_cl_n20_depth with depth_coef 10 instead of 100. Why: at 100 seed 0 was still
# on level 1 after 2,895 episodes (training success 0.40; plain n20 seeds 0 and 1 left it
# after 858 and 1,289): the auxiliary gradient, ~2x the critic's at initialisation, crowded out
# the policy's. At 10 it starts at ~20 % of the critic's.
defaults:
  - quad_gru_a3c_cl_n20_depth
name: quad_gru_a3c_cl_n20_depth10
agent:
  model:
    depth_coef: 10.0
