# @package _global_
# TD3 + both modules: the paper's method.
# Produced: results/nav_paper/nav_td3_risk__seed*.json
name: nav_risk/td3_risk
defaults:
  - override /env: nav2d
  - override /agent: td3
  - override /wrappers: risk
  - override /callbacks: default
curriculum:
- until: 0.1
  kwargs:
    num_obstacles: 0
- until: 0.3
  kwargs:
    obstacle_motion: static
env:
  kwargs:
    num_obstacles: 8
    obstacle_speed: 0.9
    obstacle_speed_jitter: 0.667
agent:
  total_timesteps: 150000
