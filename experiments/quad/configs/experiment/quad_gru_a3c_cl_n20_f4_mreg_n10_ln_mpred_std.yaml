# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred (the best pooled column) with the exploration
# noise started at std 0.37 (init_log_std -1.0) instead of 0.61 (-0.5). Why: the learned
# log-std still hardly moves at these settings (train/entropy 1.84 -> 1.60-1.62 per step over
# 5,000 episodes on _mpred_early seed 1 and _mpred_pcritic seed 2: std 0.61 -> 0.54), so the
# start value fixes the noise of every training episode, and on level 4 the noisy training
# policy succeeds in 0.44-0.63 of its episodes (100-episode window at 4,000-5,000) where the
# deterministic one scores 0.66-0.70: a third of the level-4 training episodes that end on a
# mover or a wall may end there because of the noise, and the critic and the policy learn
# from those. _n20_std tried the same at n = 20 (0.51 against 0.49 on two seeds), a base
# whose runs collapsed for other reasons that n = 10, LayerNorm and the mean penalty have
# since mended, so it is retried here. Nothing else changes. Seeds fixed before any run:
# 0 and 1 (one per core); seed 2 in a later session; all that finish are reported.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_std
agent:
  model:
    init_log_std: -1.0
