# DynamicObstacleNav-v0; kwargs are NavConfig keys (validated by the env)
id: DynamicObstacleNav-v0
n_envs: 8
kwargs: {}
vec_normalize: false
normalize_kwargs:
  norm_obs: true
  norm_reward: true
