# @package _global_
# quad_a3c_n20_f4_mreg_n10_ln (A3C: a dense layer in place of the GRU, no curriculum) on the
# mover-free world of quad_gru_a3c_cl_n20_f4_mreg_n10_ln_static: movers: false, so level 4
# keeps its density, tree size, boxes, two walls and 18 m goal but not the three crossing
# obstacles. Why: the third row of the paper's ordering (GRU-A3C + CL > GRU-A3C > A3C) on
# that world, beside quad_gru_a3c_n20_f4_mreg_n10_ln_static. weight_averaging 0.995 as in
# the curriculum column (it only adds the averaged evaluations; training is unchanged).
# Seeds and rule fixed before any run (this commit): seeds 0, 1, 2 are all run and reported,
# seed 0 first beside quad_gru_a3c_n20_f4_mreg_n10_ln_static seed 0 (one per core); the
# row's figure is the three-seed pool at each milestone; reported whatever it shows.
defaults:
  - quad_a3c_n20_f4_mreg_n10_ln
name: quad_a3c_n20_f4_mreg_n10_ln_static
env:
  kwargs:
    movers: false
agent:
  model:
    weight_averaging: 0.995
