# @package _global_
# quad_gru_a3c_cl_n20 with 4 asynchronous workers (the paper's A3C setting uses several; our
# other runs use 2, one per core). Why: with 2 workers the shared model sees gradients from
# only two episodes at a time, and every n20 training curve shows sudden collapses (success
# to 0.00 within ~150 episodes) and plateaus; more workers decorrelate the hogwild updates,
# which is the stabiliser A3C was designed around (Mnih et al. 2016, Sec. 4). On two cores
# the 4 workers share the CPUs, so steps/s stay about the same.
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_w4
agent:
  model:
    n_workers: 4
