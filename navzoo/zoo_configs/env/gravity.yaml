# GravityFromImage-v0; kwargs are GravityConfig keys (validated by the env)
id: GravityFromImage-v0
n_envs: 1
kwargs:
  image_size: 64
