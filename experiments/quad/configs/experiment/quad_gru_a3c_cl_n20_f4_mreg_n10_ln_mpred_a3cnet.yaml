# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred (the headline column) with the image encoder of
# Mnih et al. (2016)'s A3C network: conv 16 8x8 /4, conv 32 4x4 /2, dense 256 (LayerNorm
# before its ReLU), in place of our third conv layer (32 3x3 /2) flattened (encoder: a3c).
# Why: every variant since _mpred has moved the ten-seed level-4 pool by noise only, and the
# encoder is the one part of the network never varied. It ends on a 4 x 4 grid, so each
# feature cell spans about 22 degrees of the 90 degree view, and the mover head trained on it
# locates movers sideways no better than a constant on one of six seeds
# (benchmarks/quad_mover_probe.py), while movers end about 0.2 of the failure-table episodes;
# the 9 x 9 grid keeps 10 degree cells, and the dense layer learns which to keep. Nothing else
# changes (checked with --cfg job). Seeds 0-3 fixed before any run (this commit): 0 and 1
# first, one per core, then 2 and 3 each when the run on its core ends. Seeds 4-9 run only
# if the four-seed pool at 5,000 reaches 0.76 (a clear lead on _mpred's 0.69 for the same
# seeds); the column is reported whatever it shows.
# Seeds 0 and 1 ended at 0.46 and 0.44 (_mpred's same seeds 0.70 and 0.80), so seeds 2 and 3
# would need 1.07 each for the four seeds to reach 0.76: they were stopped at 77 and 367
# episodes (checkpoints written; rerunning resumes them) and their cores given to the
# ordering rows' added seeds.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_a3cnet
agent:
  model:
    encoder: a3c
