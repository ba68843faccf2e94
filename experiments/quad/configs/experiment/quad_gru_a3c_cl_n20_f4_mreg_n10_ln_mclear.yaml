# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln (the best column) with the mover-clearance reward
# term r_m (ours, not the paper's; navzoo.envs.quad.reward): below 0.5 m of predicted
# closest approach to a mover's edge over the next 1.5 s (vehicle extent removed; the
# vehicle keeps its velocity, the movers their paths), r_m = 10 (d_cpa - 0.5) per step.
# Why: 0.20-0.22 of the best models' level-4 episodes end on a mover, 18 of 20 and 21 of
# 22 of them movers it had in view, half of them hitting from the side after leaving the
# image; r_c sees only the central window now, so the -200 is the only signal and it comes
# late. r_m reads the simulator's movers, so it is a training signal only; the
# observation is the paper's. Movers exist only on level 4, so levels 1-3 are unchanged.
# The three numbers were set before any run, not tuned: 0.5 m is r_c's threshold, 1.5 s
# about 2-3 m of flight at the vehicle's speeds, and 10 per m half of r_c's slope, which
# with a random policy on level 4 (seed 1, 600 steps) gave r_m < 0 on 28 % of steps and
# a mean of -0.94 per step, near the step cost.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mclear
env:
  kwargs:
    mover_clearance_scale: 10.0
    mover_clearance_distance: 0.5
    mover_clearance_horizon: 1.5
