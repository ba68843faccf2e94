# @package _global_
# TD3 on DynamicObstacleNav-v0 without risk perception (the paper's baseline).
name: nav_td3
defaults:
  - override /env: nav2d
  - override /agent: td3
env:
  kwargs:
    num_obstacles: 8
    obstacle_speed: 0.3
