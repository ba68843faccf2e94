# parallel local jobs through hydra-joblib-launcher, one process per job
defaults:
  - joblib
n_jobs: 2
backend: loky
