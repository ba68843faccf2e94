# Ray through navzoo's own launcher plugin (hydra_plugins/navzoo_ray_launcher; pip install "navzoo[ray]"):
# each job is a ray.remote task. A local cluster (all of this machine's cores) or an existing one:
#   navzoo train -m experiment=demo seed=0,1 hydra/launcher=navzoo_ray
#   navzoo train -m seed=0,1,2 hydra/launcher=navzoo_ray hydra.launcher.init.address=auto
_target_: hydra_plugins.navzoo_ray_launcher.ray_launcher.NavzooRayLauncher
init:  # keyword arguments of ray.init()
  address: null  # null: start a local Ray cluster; auto or ray://HOST:10001: join a running one
  num_cpus: null  # null: the machine's cores (a local cluster only)
  include_dashboard: false
remote:  # ray.remote() options of each job
  num_cpus: 1
  max_retries: 0  # a failed training run is reported, not rerun
