# @package _global_
# quad_gru_a3c_cl_n20_f4 (the last 4 depth images) with 4 workers. Why: the two best
# non-privileged variants so far are _n20_f4 (0.49 pooled at 5,000 over 2 seeds) and
# _n20_w4 (the best milestone, 0.59 at 3,000); they address different things (seeing
# motion, decorrelating the hogwild updates).
defaults:
  - quad_gru_a3c_cl_n20_f4
name: quad_gru_a3c_cl_n20_f4_w4
agent:
  model:
    n_workers: 4
