# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred, unchanged, trained on QuadDepthAvoid-v0 after the
# two env fixes of commit f5212a3 (movers drawn where the next step meets them, near plane
# 0.01 m). Why a new name: every _mpred result (and every other committed GRU-A3C / SB3
# result) was trained on the env before the fixes; this column is the re-baseline on the
# fixed env, so later variants compare against a baseline trained on the same images. Three
# models trained on the old images gained 0.01-0.03 when flown on the fixed env (100
# failure-table courses); whether training on it does better is what this column measures.
# Seeds and rule fixed before any run (this commit): seeds 0 and 1, then 2 and 3; all are
# reported against _mpred's same seeds (0.70 / 0.80 / 0.66 / 0.60, pooled 0.69 at 5,000);
# seeds 4-9 follow only if seeds 0-3 pool >= 0.72 (the issue's target) at 5,000.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_env2
