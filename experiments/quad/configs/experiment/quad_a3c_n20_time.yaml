# @package _global_
# quad_a3c_n20 with the fraction of the step budget left in obs["state"] (observe_time, Pardo et
# al. 2018). The -200 time-out penalty depends on a step count the agent could not see; the
# n20 runs collapsed mid-run into flying at minimum speed until time-out (the collapsed
# constant-lr policy's forward action was -0.95 on every inspected level-4 course).
defaults:
  - quad_a3c_n20
name: quad_a3c_n20_time
env:
  kwargs:
    observe_time: true
