# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred (the best column) with the linear learning-rate
# schedule ending at 1e-4, half its start, instead of 0 (lr_final: 1e-4). Why: _mpred's
# pooled level-4 success was still rising by about 0.10 per 1,000 episodes from 4,000 to
# 5,000 (0.58 -> 0.68 over ten seeds) while its rate fell from 4e-5 to 0, and the three
# noise variants since moved by 0.03 at most in that stretch (_mpred_fstd: 0.62 -> 0.63),
# so the annealed rate may be what ends the level-4 learning. The weight average (0.995, in
# _mpred) still gives an end-of-run smoothed policy, played at every milestone as the
# ..._averaged column. The one earlier run with a floor (_f4_mreg_ln_demote_floor) also
# had demotion, whose collapses decided it, so the floor alone is untested. 1e-4 is the
# paper's constant rate, not tuned. Seeds 0-3 fixed before any run (this commit): 0 and
# 1 first, one per core, then 2 and 3 each when the run on its core ends.
# Seeds 0-3 pooled 0.715 at 5,000 (143 of 200; _mpred's same seeds 0.69), just under
# 0.72, so seeds 4-9 were fixed after those four results and before any of their runs,
# to compare with _mpred over the same ten seeds; the column's verdict is its ten-seed
# pool, whatever it is, with no further seeds added on its result.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_lrf
agent:
  model:
    lr_final: 0.0001
