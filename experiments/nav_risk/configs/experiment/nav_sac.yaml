# @package _global_
name: nav_sac
defaults:
  - override /env: nav2d
  - override /agent: sac
env:
  kwargs:
    num_obstacles: 8
    obstacle_speed: 0.3
