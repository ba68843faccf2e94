# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg with curriculum demotion: a full 100-episode window below
# 10 % success at the current level moves the level down one (the window restarts; the
# 0.75 promotion rule is unchanged). Why: the recurring failure of the curriculum runs is
# a collapse after a promotion into a degenerate policy (circling at low speed until the
# time-out, spinning out of bounds, crashing early) that lasts 500-2,000 episodes
# (_f4_mreg seed 0 on level 2: window success 0.00, forward -0.74 / yaw 0.74, 10 of 10
# level-2 courses timed out). A policy that succeeds almost never earns almost no goal
# reward to climb out with; back on the level below it succeeded before the promotion.
# The threshold 0.1 was set below every level-4 arrival window of the _f4 and _f4_mreg
# runs (0.13-0.29), so an ordinary promotion is not undone.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg
name: quad_gru_a3c_cl_n20_f4_mreg_demote
agent:
  curriculum:
    demote: 0.1
