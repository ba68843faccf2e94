# @package _global_
# quad_gru_a3c_cl_n20_f4 on the "early_movers" curriculum (levels: early_movers): levels 2
# and 3 also hold one and two movers at the top level's 0.5 m/s; level 4 is unchanged, so
# the level-4 table stays comparable (ours, not the paper's). Why: in the failure table
# (benchmarks/results/quad_failures.md) movers end 0.18-0.29 of the level-4 episodes of
# every curriculum model, and on the standard curriculum the first mover is met on
# level 4, which the runs reach after 2,100-4,000 of their 5,000 episodes. The privileged
# _n20_beta_movers run, which saw the movers' states and still hit them, pointed at too
# few episodes with movers rather than at what the model sees. One and two movers were
# chosen before any run, not tuned.
defaults:
  - quad_gru_a3c_cl_n20_f4
name: quad_gru_a3c_cl_n20_f4_early
env:
  kwargs:
    levels: early_movers
