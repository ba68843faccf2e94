# @package _global_
# path selection: passability of 5 sectors over [-90, 90] deg
wrappers:
  - _target_: navzoo.wrappers.Passability
    mode: laser
    num_sectors: 5
    horizon: 2.0
    heading_reward: 0.0
