# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_ln with demotion (demote: 0.1, as _f4_mreg_demote) and the
# linear schedule ending at the paper's constant learning rate instead of 0 (2e-4 ->
# lr_final 1e-4). Why: each of LayerNorm (the level-1 stall of _f4_mreg seed 2) and
# demotion (the post-promotion collapses of _f4_mreg_demote seed 0) mended one failure,
# and in every run so far the level-4 phase starts late (2,098-3,569 episodes), when the
# annealed rate is down to 29-58 % of its start and falling to 0 at 5,000: the level-4
# training window of _f4_mreg seed 0 was still rising (0.24 at 2,927 -> 0.58 at 4,585)
# while its learning rate vanished. With the floor the level-4 phase learns at >= 1e-4.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_ln
name: quad_gru_a3c_cl_n20_f4_mreg_ln_demote_floor
agent:
  model:
    lr_final: 0.0001
  curriculum:
    demote: 0.1
