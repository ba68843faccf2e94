# Ray through hydra-ray-launcher (pip install "navzoo[ray]"): local or an existing cluster
#   navzoo train -m seed=0,1,2 hydra/launcher=navzoo_ray
defaults:
  - ray
ray:
  init:
    address: null
  remote:
    num_cpus: 2
