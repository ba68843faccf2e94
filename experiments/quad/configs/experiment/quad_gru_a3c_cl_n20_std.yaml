# @package _global_
# quad_gru_a3c_cl_n20 with the exploration noise started at std 0.37 (init_log_std -1.0)
# instead of 0.61 (-0.5). Why: on every n20 training curve the learned log-std hardly moved
# (entropy 1.84 -> 1.77 per step over 5,000 episodes), so the start value fixes the noise;
# the promotion threshold (0.75) is met by the noisy training policy, and the deterministic
# one already flew better than it (training success ~0.5 when evaluation gave 0.68).
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_std
agent:
  model:
    init_log_std: -1.0
