# GravityFromImage-v0; kwargs are GravityConfig keys (validated by the env)
defaults:  # typed by navzoo.zoo.schema
  - /schema/env/env@_here_
  - _self_
id: GravityFromImage-v0
n_envs: 1
kwargs:
  image_size: 64
