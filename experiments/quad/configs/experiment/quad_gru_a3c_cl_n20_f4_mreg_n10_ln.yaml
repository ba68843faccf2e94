# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10 with LayerNorm on the conv and state branches
# (layer_norm: true, as in _f4_mreg_ln). Why: _n10 seeds 0 and 1 ended at 0.66 and 0.60,
# but seed 2 sat on level 1 until 3,262 episodes (0.24 at 5,000), as _f4_mreg seed 2 had
# until 2,964; LayerNorm mended that seed's level-1 stall in _f4_mreg_ln (level 2 at 732
# episodes). Run first on seed 2, the seed that stalled.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln
agent:
  model:
    layer_norm: true
