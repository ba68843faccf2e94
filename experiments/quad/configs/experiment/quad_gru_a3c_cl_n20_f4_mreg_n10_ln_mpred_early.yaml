# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred (the best pooled column) on the "early_movers"
# curriculum (levels: early_movers): levels 2 and 3 also hold one and two movers at the top
# level's 0.5 m/s; level 4 is unchanged, so the level-4 table stays comparable (ours, not
# the paper's). Why: movers still end 0.12-0.26 of _mpred's failure-table episodes while
# static obstacles end 0.03-0.09, so they are most of what is left; on the standard levels
# the first mover, and the mover head's first target, come on level 4 (after 1,256-2,529
# episodes), while here the head and the policy meet movers from level 2 (~500-900
# episodes). _n20_f4_early (this level set on the 20-step, un-normed config) collapsed
# on levels 2-3 on both seeds; the collapses it shared with other un-normed runs are what
# LayerNorm and 10-step rollouts mended, so the level set is tried again on the settings
# that no longer collapse. Nothing else changes (weight_averaging stays: it does not
# change training). Seeds fixed before any run: 0, 1 and 2, run in that order, all
# reported.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_early
env:
  kwargs:
    levels: early_movers
