# @package _global_
# TD3 + both modules (the paper's method) on DynamicObstacleNav-v0, trained on the paper's curriculum of worlds:
# no obstacles (10 % of the budget), static obstacles (20 %), then dynamic obstacles at speeds
# drawn from [0.3, 1.5] m/s (covering both speeds of the nav_paper test cells).
name: nav_td3_risk
defaults:
  - override /env: nav2d
  - override /agent: td3
  - override /wrappers: risk
env:
  kwargs:
    num_obstacles: 8
    obstacle_speed: 0.9
    obstacle_speed_jitter: 0.667
agent:
  total_timesteps: 150000
curriculum:
  - until: 0.1
    kwargs: {num_obstacles: 0}
  - until: 0.3
    kwargs: {obstacle_motion: static}
