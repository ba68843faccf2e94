# QuadDepthAvoid-v1; kwargs are QuadConfig keys (validated by the env)
defaults:  # typed by navzoo.zoo.schema
  - /schema/env/vec_env@_here_
  - _self_
id: QuadDepthAvoid-v1
n_envs: 2                 # SB3 baselines only; A3C runs one env per worker
kwargs:
  level: 4
vec_normalize: true       # SB3 baselines: rewards only (+-200 terms), like A3C's reward_scale;
normalize_kwargs:         # the state is already normalised and the depth image stays uint8
  norm_obs: false
  norm_reward: true
