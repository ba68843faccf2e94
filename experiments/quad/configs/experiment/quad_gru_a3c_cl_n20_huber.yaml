# @package _global_
# quad_gru_a3c_cl_n20 with a Huber critic loss (linear beyond |R - V| = 1 in scaled units).
# Why: on the training curves of both quad_gru_a3c_cl_n20 seeds and of quad_gru_a3c_n20 seed 1,
# spikes of train/value_loss (8-25 against ~0.5-3) came just before the training success
# collapsed; the critic shares the conv + GRU trunk with the actor.
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_huber
agent:
  model:
    value_loss: huber
