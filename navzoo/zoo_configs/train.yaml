# navzoo train: compose an env, an agent, wrappers, callbacks and an experiment preset.
#   navzoo train experiment=nav_risk/td3 seed=3
#   navzoo train -m seed=0,1,2      (parallel with the joblib launcher; hydra/launcher=navzoo_slurm for SLURM)
defaults:
  - /schema/train@_here_  # the types of every key (navzoo.zoo.schema): a bad override fails before any run folder
  - _self_  # before the groups: they and the experiment preset override the values below
  - env: nav2d
  - agent: td3
  - callbacks: default
  - wrappers: none  # after callbacks: a wrappers option may add its metric callbacks (wrappers=slam)
  - experiment: nav_risk/td3
  - override hydra/launcher: navzoo_joblib  # -m sweeps run in parallel local processes

seed: 0
# run folder: <run_root>/<name>/<seed>/ (name comes from the experiment)
run_root: runs
name: ???  # set by the experiment preset
resume: true
torch_threads: 1

hydra:
  # research variants of the presets live in a checkout's experiments/<paper>/configs/experiment/
  # (not in the wheel); navzoo train adds them to hydra.searchpath when run from a checkout
  job:
    chdir: false
  run:
    dir: ${run_root}/${name}/${seed}
  sweep:
    dir: ${run_root}/${name}
    subdir: ${seed}
  callbacks:
    check_overrides:  # bool keys take true or false only (not off/no/0); swept values fit the schema
      _target_: navzoo.zoo.schema.OverrideCheck
# training curriculum of worlds: [{until: fraction of total_timesteps, kwargs: {env keywords}}, ...];
# the last stage is the experiment's env itself. Empty: no curriculum.
curriculum: []
