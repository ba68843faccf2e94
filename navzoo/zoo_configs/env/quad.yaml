# QuadDepthAvoid-v0; kwargs are QuadConfig keys (validated by the env)
id: QuadDepthAvoid-v0
n_envs: 2                 # SB3 baselines only; A3C runs one env per worker
kwargs:
  level: 4
vec_normalize: false
normalize_kwargs:
  norm_obs: true
  norm_reward: true
