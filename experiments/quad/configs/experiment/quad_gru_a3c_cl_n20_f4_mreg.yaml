# @package _global_
# quad_gru_a3c_cl_n20_f4 with the pre-tanh mean penalty of SAC's reference code
# (mean_reg: 1e-3, rlkit's policy_mean_reg_weight; not tuned). Why: Gaussian runs keep
# collapsing onto the bounds of the action box: _f4_early seed 1 on level 2 to a
# saturated mean (yaw -1.00, forward 0.95 on 10 level-2 courses, every episode out of
# bounds or crashed after ~31 steps; it needed ~2,000 episodes to climb out), _f4_early
# seed 0 on level 3 to circling at minimum speed (forward -0.96, yaw 1.00, every episode
# a time-out), _n20_movers on level 4 to the minimum speed, never left. At |u| > 4 the
# tanh passes < 0.1 % of the policy gradient, while the penalty's pull 2e-3 u does not
# vanish. On the standard curriculum, because _f4_early seed 1 showed the early-movers
# curriculum stalls promotion (never past level 2 in 5,000 episodes).
defaults:
  - quad_gru_a3c_cl_n20_f4
name: quad_gru_a3c_cl_n20_f4_mreg
agent:
  model:
    mean_reg: 0.001
