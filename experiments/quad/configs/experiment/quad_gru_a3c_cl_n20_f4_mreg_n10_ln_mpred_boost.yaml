# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred (the best pooled column) with its exploration
# noise raised at the start and annealed back: log_std_boost 0.25 on the learned log-std
# (start std 0.78, as _mpred_noise), falling linearly to 0 at episode 3,000, so from there
# on the noise is _mpred's learned one (about 0.55-0.6). Why: _mpred_noise (std 0.78
# throughout) learned level 4 sooner (pooled 0.59 at 3,000 on seeds 0 and 1 against 0.33
# for _mpred's same seeds) but ended lower (0.58 at 5,000 against 0.75), while less noise
# (_mpred_std, 0.37) lost the static obstacles (0.42). This asks whether the early noise's
# gain can be kept without its late cost. 3,000 is where _mpred_noise's lead was largest;
# the choice comes from the milestone evaluations of earlier runs, as every variant's does.
# Nothing else changes. Seeds fixed before any run: 0 and 1 (one per core); all that
# finish are reported.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_boost
agent:
  model:
    log_std_boost: 0.25
    log_std_boost_episodes: 3000
