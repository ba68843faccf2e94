# @package _global_
# both modules (the paper's full method); they share one tracker
wrappers:
  - _target_: navzoo.wrappers.CollisionProbability
    mode: laser
    k: 3
    risk_penalty: 0.0
  - _target_: navzoo.wrappers.Passability
    mode: laser
    num_sectors: 5
    horizon: 2.0
    heading_reward: 0.0
