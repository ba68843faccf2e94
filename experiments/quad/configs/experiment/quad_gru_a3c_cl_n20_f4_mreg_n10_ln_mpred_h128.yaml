# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred with hidden_size: 128 (the GRU, the actor's and
# critic's input, and the mover head's): 0.31 M parameters against 0.70 M, of which the GRU
# holds 0.27 M against 0.64 M (its input is the 577-wide conv + state features). Why: the one
# capacity change measured on this lineage, _mpred_a3cnet (0.66 M more in a dense encoder
# layer), slowed the level-4 phase (seeds 0 and 1 pool 0.45 against 0.75) and its probe showed
# no better mover features, and _mpred's pooled level-4 success is still rising at 5,000; a
# smaller core is the opposite direction. 128 (a halving) was fixed before any run. Seeds 0-3
# were fixed before any run (this commit); seeds 2 and 3 follow only if seeds 0 and 1 pool
# >= 0.75 at 5,000 (_mpred's same seeds: 0.75), seeds 4-9 only if seeds 0-3 pool >= 0.76.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_h128
agent:
  model:
    hidden_size: 128
