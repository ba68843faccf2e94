# @package _global_
# quad_gru_a3c_cl_n20 with both the Beta policy (_n20_beta) and 4 workers (_n20_w4). Why:
# the two address different failures. The Beta removed the minimum-speed collapse (no Beta
# seed stayed there) but left level-4 collisions and noisy milestones; 4 workers gave the
# best pooled milestone so far (0.59 at 3,000 episodes) by decorrelating the hogwild
# updates, but its seeds still collapsed between milestones.
defaults:
  - quad_gru_a3c_cl_n20_beta
name: quad_gru_a3c_cl_n20_beta_w4
agent:
  model:
    n_workers: 4
