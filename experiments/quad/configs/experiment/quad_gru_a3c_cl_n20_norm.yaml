# @package _global_
# quad_gru_a3c_cl_n20 with the state vector standardised by running statistics
# (normalize_vector: SB3 VecNormalize-style, mean / variance of every state seen, clipped
# to +-10). Why: level 1 took 750-1,800 episodes on every curriculum run, and the
# deterministic policy of a run still on level 1 at 1,400 episodes had not learned to
# steer to the goal at all (slope of yaw action on goal bearing -0.02, against 3.29 for
# the trained model). The bearing is stored / pi, so the misses that matter read 0.0-0.1,
# and many other entries vary by 0.01-0.1 against +-1 for the quaternion's yaw part.
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_norm
agent:
  model:
    normalize_vector: true
