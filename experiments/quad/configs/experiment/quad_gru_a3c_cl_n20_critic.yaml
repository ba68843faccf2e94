# @package _global_
# quad_gru_a3c_cl_n20 with a critic of its own (conv, dense and GRU trunk; SB3's
# share_features_extractor=False) instead of a value head on the actor's GRU. Why: on the
# n20 training curves spikes of train/value_loss (8-25 against 0.5-3) came just before the
# collapses of training success, and with one trunk every such spike also rewrites the
# actor's features; the Huber loss (_huber) only bounded the spike's size. The model costs
# about twice the compute per step.
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_critic
agent:
  model:
    separate_critic: true
