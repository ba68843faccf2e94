# @package _global_
# make demo: TD3 on DynamicObstacleNav-v0 with a budget that trains in a few minutes on 2 cores.
name: demo
defaults:
  - override /env: nav2d
  - override /agent: td3
env:
  kwargs:
    num_obstacles: 4
    obstacle_speed: 0.3
agent:
  total_timesteps: 40000
  model:
    learning_starts: 1000
callbacks:
  eval_freq: 20000
  n_eval_episodes: 10
  checkpoint_freq: 20000
  final_eval_episodes: 20
