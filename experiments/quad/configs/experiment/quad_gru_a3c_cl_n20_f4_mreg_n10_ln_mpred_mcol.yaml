# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred (the best pooled column) with a second auxiliary
# head: per strip of 6 image columns (14 strips, 6.4 degrees each), the fraction of the next
# depth image's pixels that show a mover (mover_columns: 6, targets from the env's
# info['mover_columns'], info_mover_columns: 6, pybullet's segmentation buffer; a training
# signal only, the policy sees the paper's observation). Why: the mover probe
# (benchmarks/quad_mover_probe.py) shows _mpred's head hardly learned where the movers are
# from the image (sideways position 0.10-0.13 against 0.09-0.19 for the best constant) and
# never which way they go, with 4 or 8 images (_mpred_f8); a mover looks like a tree in
# one depth image, and this dense, image-aligned target asks the encoder for exactly what
# tells them apart. Levels 1-3 have no movers, so the target there is all zeros.
# mover_columns_coef 0.2, fixed before any run with benchmarks/quad_aux_gradients.py (30
# level-4 rollouts of 10 steps, episode seeds from 7,900,000, untrained head): on the
# _mpred seed 1 model (benchmarks/checkpoints) the head's trunk gradient is 12.4 x coef
# against 8.2 for the rest of the loss (medians), on a fresh model 39.3 x coef against
# 13.9, so 0.2 puts it at 30 % and 56 % (mover_coef 0.2 gave 31 % and 53 %).
# Seed count fixed before any run: five (0-4), all counted.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_mcol
env:
  kwargs:
    info_mover_columns: 6
agent:
  model:
    mover_columns: 6
    mover_columns_coef: 0.2
