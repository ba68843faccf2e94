# @package _global_
# risk perception: top-3 collision-probability obstacles from the laser tracker
wrappers:
  - _target_: navzoo.wrappers.CollisionProbability
    mode: laser
    k: 3
    risk_penalty: 0.0
