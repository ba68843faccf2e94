# @package _global_
# TD3 on DynamicObstacleNav-v0, the paper's curriculum of worlds, no perception modules (the baseline row).
# Produced: results/nav_paper/nav_td3__seed*.json
name: nav_risk/td3
defaults:
  - override /env: nav2d
  - override /agent: td3
  - override /wrappers: none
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
