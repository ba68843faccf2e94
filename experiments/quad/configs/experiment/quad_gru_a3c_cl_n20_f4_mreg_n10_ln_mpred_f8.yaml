# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred (the best pooled column) seeing the last 8 depth
# images instead of 4 (depth_frames: 8, 0.7 s; the config's maximum); nothing else changes.
# Why: the mover-prediction head of _mpred learned where the movers are but not where they
# go (sideways-velocity error 0.22 against 0.20 for a constant, seed 1's final model), and
# movers still end 0.16-0.26 of its level-4 episodes. A level-4 mover crosses at 0.5 m/s,
# 5 cm per 0.1 s frame: at 84 px over 90 degrees (1.07 deg per px) that is about 1 px per
# frame at 3 m and 0.5 px at 6 m, so 4 images (0.3 s) show it move 1.5-3 px and 8 images
# (0.7 s) 3.5-7 px. The head stays on as the probe of whether the motion became readable.
# Seed count fixed before any run: five (0-4), all counted; seeds 0-2 first (0 and 1 pinned
# one per core, 2 beside them).
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_f8
env:
  kwargs:
    depth_frames: 8
