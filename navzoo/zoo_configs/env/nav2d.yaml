# DynamicObstacleNav-v0; kwargs are NavConfig keys (validated by the env)
defaults:  # typed by navzoo.zoo.schema
  - /schema/env/vec_env@_here_
  - _self_
id: DynamicObstacleNav-v0
n_envs: 8
kwargs: {}
vec_normalize: false
normalize_kwargs:
  norm_obs: true
  norm_reward: true
