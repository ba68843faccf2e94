# @package _global_
# quad_gru_a3c_cl_n20_f4_early with the pre-tanh mean penalty of SAC's reference code
# (mean_reg: 1e-3, rlkit's policy_mean_reg_weight; not tuned). Why: _f4_early seed 1
# collapsed on level 2 at ~1,100 episodes to a saturated mean (yaw -1.00, forward 0.95
# on 10 level-2 courses, every episode out of bounds or crashed after ~31 steps) and
# needed ~2,000 episodes to climb out; _f4_early seed 0 fell into 200-step time-outs on
# level 3; _n20_movers collapsed onto the minimum speed on level 4 and never left it.
# At |u| > 4 the tanh passes < 0.1 % of the policy gradient, while the penalty's pull
# 2e-3 u does not vanish.
defaults:
  - quad_gru_a3c_cl_n20_f4_early
name: quad_gru_a3c_cl_n20_f4_early_mreg
agent:
  model:
    mean_reg: 0.001
