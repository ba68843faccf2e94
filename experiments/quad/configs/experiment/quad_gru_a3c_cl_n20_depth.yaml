# @package _global_
# quad_gru_a3c_cl_n20 with an auxiliary task: predict the next depth image (min-pooled over
# 4 x 4 cells, 21 x 21) from the GRU's output and the action (Mirowski et al. 2017, A3C with
# depth prediction). Why: half of the level-4 collisions are with movers the policy had in
# view (benchmarks/results/quad_failures.md), and a stack of 4 images (_n20_f4) did not
# reduce them; predicting the next image trains the encoder and the GRU to model how the
# view moves. depth_coef 100, fixed before any run from trunk-gradient norms on 30 rollouts
# (training seed 1): at initialisation the aux gradient is then ~2x the critic's (0.04 x
# 100 against 2.2), on the trained quad_gru_a3c_cl_n20 model ~10 % of it (0.11 x 100
# against 111, the policy's 68), so it shapes the features early and still counts late.
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_depth
agent:
  model:
    depth_prediction: 4
    depth_coef: 100.0
