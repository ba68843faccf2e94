# @package _global_
# TD3 without the modules on the issue-3 protocol: no curriculum, 8 obstacles at a fixed 0.3 m/s, the agent's
# default budget (200k steps). Its nav_paper rows were trained under this config's earlier name, nav_td3, before
# nav_td3 became the curriculum baseline of the nav_risk experiments.
name: nav_td3_flat
defaults:
  - override /env: nav2d
  - override /agent: td3
  - override /wrappers: none
env:
  kwargs:
    num_obstacles: 8
    obstacle_speed: 0.3
