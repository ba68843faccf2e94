# @package _global_
# GRU-A3C without the curriculum (every episode on level 4) at the settings of the best
# curriculum column, quad_gru_a3c_cl_n20_f4_mreg_n10_ln: 4 depth images, pre-tanh mean
# penalty 1e-3, 10-step rollouts, LayerNorm, lr 2e-4 annealed. Why: the paper's ordering
# (GRU-A3C + CL > GRU-A3C > A3C) was so far only measured at n = 20 with one image, where
# GRU-A3C's one seed that did not collapse reached 0.68 at 5,000; whether the curriculum
# still helps at the best settings had not been measured. Nothing else changed.
# Seeds 0-2 fixed before their runs. Seed 3 added in a later session (fixed in its commit,
# before its run, with quad_a3c_n20_f4_mreg_n10_ln seed 2): the curriculum's lead over this
# row at 5,000 is inside both intervals on three seeds; reported whatever it shows.
defaults:
  - quad_gru_a3c_n20
name: quad_gru_a3c_n20_f4_mreg_n10_ln
env:
  kwargs:
    depth_frames: 4
agent:
  model:
    mean_reg: 0.001
    n_steps: 10
    layer_norm: true
