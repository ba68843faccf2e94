# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg with LayerNorm on the conv and state branches before their
# last ReLU (layer_norm: true; Ba et al. 2016). Why: _f4_mreg seed 2 sat on level 1 for
# 2,500 episodes at ~0.25 training success with a yaw action blind to the goal bearing
# (least-squares slope 0.01 on 20 level-1 courses, seeds 7,000,000+; 3.38 for seed 0), the
# failure that also stalled _n20_gae, _n20_critic and _n20_g995 on level 1. Its conv
# features had grown 70x (mean activation 0.85 against 0.012 for seed 0; 305 of 512 never
# active), so the image part of the GRU input varied 20x more than the state part and
# drowned the bearing. The norm keeps either branch from outgrowing the other, against
# the growing-feature loss of plasticity (Lyle et al. 2023).
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg
name: quad_gru_a3c_cl_n20_f4_mreg_ln
agent:
  model:
    layer_norm: true
