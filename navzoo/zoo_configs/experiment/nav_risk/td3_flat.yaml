# @package _global_
# TD3 trained 200k steps on slow obstacles only, no curriculum, no modules.
# Produced: results/nav_paper/nav_td3_flat__seed*.json
name: nav_risk/td3_flat
defaults:
  - override /env: nav2d
  - override /agent: td3
  - override /wrappers: none
  - override /callbacks: default
env:
  kwargs:
    num_obstacles: 8
    obstacle_speed: 0.3
