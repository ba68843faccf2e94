# @package _global_
# quad_gru_a3c_n20_f4_mreg_n10_ln (GRU-A3C, no curriculum, every episode on level 4) on the
# mover-free world of quad_gru_a3c_cl_n20_f4_mreg_n10_ln_static: movers: false, so level 4
# keeps its density, tree size, boxes, two walls and 18 m goal but not the three crossing
# obstacles. Why: the curriculum column reached 0.825 [0.77, 0.87] on that world over seeds
# 0-3; the paper's ordering (GRU-A3C + CL > GRU-A3C > A3C) needs this row and
# quad_a3c_n20_f4_mreg_n10_ln_static on the same world. weight_averaging 0.995 as in the
# curriculum column (it only adds the averaged evaluations; training is unchanged).
# Seeds and rule fixed before any run (this commit): seeds 0, 1, 2 are all run and reported,
# seed 0 first beside quad_a3c_n20_f4_mreg_n10_ln_static seed 0 (one per core); the row's
# figure is the three-seed pool at each milestone, set against the curriculum column's pool
# over its seeds 0-2 and all its seeds; reported whatever it shows.
defaults:
  - quad_gru_a3c_n20_f4_mreg_n10_ln
name: quad_gru_a3c_n20_f4_mreg_n10_ln_static
env:
  kwargs:
    movers: false
agent:
  model:
    weight_averaging: 0.995
