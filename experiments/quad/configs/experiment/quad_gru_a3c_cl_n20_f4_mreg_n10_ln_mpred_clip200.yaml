# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred with max_grad_norm: 200 instead of 40. Why: a review
# of the update measured the gradient norm before clipping on the shipped _mpred model (seed 1)
# flying level 4 with sampled actions (episode seeds from 7,400,000, about 3,000 steps): median
# 10.3 over all updates, 13 % of them clipped at 40, but a median of 95 (max 187) on the rollouts
# that end in a crash, 6 of 8 clipped, so the -200 collision signal reaches the shared Adam at
# about 0.42 (down to 0.21) of its loss weight: reward_scale 0.01 makes a crash -2 where Mnih
# et al.'s clip of 40 met rewards clipped to +-1. 200, just above the largest norm measured,
# was fixed before any run; clipping stays as a guard. Seeds 0-3 were fixed before any run
# (this commit); seeds 2 and 3 follow only if seeds 0 and 1 pool >= 0.75 at 5,000 (_mpred's
# same seeds: 0.75), seeds 4-9 only if seeds 0-3 pool >= 0.76.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_clip200
agent:
  model:
    max_grad_norm: 200.0
