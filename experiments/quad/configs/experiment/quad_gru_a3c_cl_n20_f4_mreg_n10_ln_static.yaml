# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln (the best column without the mover head) on the paper's
# kind of world: the same four levels with movers: false, so level 4 keeps its density, tree
# size, boxes, two walls and 18 m goal but not the three obstacles crossing the corridor at
# 0.5 m/s. Why: the spec's levels differ in "obstacle density, goal distance, obstacle size";
# the movers are ours (issue 5: "optional moving obstacles at the top level"), and on every
# failure table since the first they end 0.14-0.33 of the level-4 episodes, with 47 agent
# variants unable to remove them. This column measures the paper's claim (0.72 at 5,000) on a
# world without that addition; the default (movers) columns stay the main results. The
# mover-prediction head is left out (no movers, no target); weight_averaging 0.995 only adds
# the averaged evaluations (training is unchanged), as in _mpred. Training and the milestone
# and final evaluations all fly movers: false (the evaluator builds its env from this spec).
# Seeds and rule fixed before any run (this commit): seeds 0-3 are all run and reported
# (0 and 1 first, one per core), compared with _n10_ln's same seeds on the mover world; the
# column's figure is the four-seed pool at 5,000; seeds 4-9 follow only if it is >= 0.72, so
# a claim of the target rests on ten seeds like the ten-seed mover columns.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_static
env:
  kwargs:
    movers: false
agent:
  model:
    weight_averaging: 0.995
