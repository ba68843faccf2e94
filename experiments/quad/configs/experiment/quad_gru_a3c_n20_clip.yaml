# @package _global_
# quad_gru_a3c_n20 with the gradient norm clipped at 0.5 (SB3's A2C default) instead of 40. The
# n = 20 runs collapsed mid-run into flying at minimum speed until time-out, after value-
# loss spikes; Adam is nearly invariant to a uniform gradient scale, so the tighter clip
# mainly stops a spike from moving the shared trunk further than an ordinary update.
defaults:
  - quad_gru_a3c_n20
name: quad_gru_a3c_n20_clip
agent:
  model:
    max_grad_norm: 0.5
