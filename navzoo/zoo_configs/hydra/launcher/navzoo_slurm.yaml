# SLURM through hydra-submitit-launcher (pip install "navzoo[slurm]"):
#   navzoo train -m seed=0,1,2 hydra/launcher=navzoo_slurm hydra.launcher.partition=cpu
defaults:
  - submitit_slurm
timeout_min: 120
cpus_per_task: 2
mem_gb: 8
tasks_per_node: 1
nodes: 1
