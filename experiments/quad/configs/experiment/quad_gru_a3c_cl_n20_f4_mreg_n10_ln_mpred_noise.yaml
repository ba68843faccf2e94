# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred (the best pooled column) with the exploration
# noise started at std 0.78 (init_log_std -0.25) instead of 0.61 (-0.5). Why: _mpred_std,
# the same column at std 0.37, pooled 0.42 at 5,000 against 0.75 on the same two seeds; its
# training policy did worse on level 4 (100-episode success 0.17-0.32 against 0.43-0.64) and
# its models hit static obstacles in 0.32-0.56 of the failure-table episodes against
# 0.03-0.04. The learned std does not move on its own (entropy per step flat from 3,000
# episodes in every run), so its start value is the column's exploration, and the one
# measured step, 0.61 -> 0.37, cost 0.33. This asks whether the next step up helps: the
# noisier policy may also promote later (the 0.75 threshold is met by the noisy policy).
# Nothing else changes. Seeds fixed before any run: 0 and 1 (one per core); a third in a
# later session if these two are not negative; all that finish are reported. Seeds 2 and 3
# fixed on 2026-12-20 while 0 and 1 were at about 3,500 episodes, before their 4,000 and
# 5,000 evaluations existed; they are run whatever 0 and 1 give, and reported with them.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_noise
agent:
  model:
    init_log_std: -0.25
