# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred (the best pooled column) with a fixed exploration
# std schedule in place of the learned log-std: exploration_std 0.61 (the learned std's start,
# exp(-0.5)) falling linearly to 0.37 (exp(-1), _mpred_std's constant) at 5,000 episodes, on
# the learning rate's clock. The policy gradient and the entropy bonus no longer move the
# noise. Why: _mpred_boost's added noise was undone by the learned log-std shrinking under it
# (its entropy at 5,000 was below _mpred's), so a boost on a learned std cannot test a noise
# schedule; quad_experiments.md named this form as the one left untried. The schedule keeps
# _mpred's noise for levels 1-3 (std 0.61-0.54 over the first ~1,500 episodes, where _mpred's
# learned std is ~0.6) and lowers it during the level-4 phase, where the evaluation plays the
# deterministic mean: _mpred's learned std only drifts to ~0.54 by 5,000 (entropy 1.60-1.62 per
# step), while _mpred_std's 0.37 throughout lost the static obstacles (0.42), so low noise is
# tried only late. The end value is _mpred_std's, not tuned. Nothing else changes. Seeds fixed
# before any run: 0 and 1 (one per core); seeds 2 and 3 added after seeds 0 and 1's 3,000
# evaluations and before their 4,000 ones existed, to run as soon as 0 and 1 finish (the
# session clock leaves room for them); all that finish are reported.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_fstd
agent:
  model:
    exploration_std: 0.61
    exploration_std_final: 0.37
