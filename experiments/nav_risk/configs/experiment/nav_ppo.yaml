# @package _global_
name: nav_ppo
defaults:
  - override /env: nav2d
  - override /agent: ppo
env:
  kwargs:
    num_obstacles: 8
    obstacle_speed: 0.3
