# @package _global_
# A3C (a dense layer in place of the GRU) without the curriculum at the settings of the best
# curriculum column, quad_gru_a3c_cl_n20_f4_mreg_n10_ln: 4 depth images, pre-tanh mean
# penalty 1e-3, 10-step rollouts, LayerNorm, lr 2e-4 annealed. Why: the third column of the
# paper's ordering (GRU-A3C + CL > GRU-A3C > A3C) at those settings, beside
# quad_gru_a3c_n20_f4_mreg_n10_ln; at n = 20 with one image A3C scored 0.00 throughout.
# Seeds 0 and 1 fixed before their runs. Seed 2 added in a later session (fixed in its
# commit, before its run, with quad_gru_a3c_n20_f4_mreg_n10_ln seed 3) so that the row has
# the three seeds the issue asks for where the budget allows; reported whatever it shows.
defaults:
  - quad_a3c_n20
name: quad_a3c_n20_f4_mreg_n10_ln
env:
  kwargs:
    depth_frames: 4
agent:
  model:
    mean_reg: 0.001
    n_steps: 10
    layer_norm: true
