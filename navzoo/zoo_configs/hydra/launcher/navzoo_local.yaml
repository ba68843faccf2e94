# submitit's local executor (separate processes on this machine; used by the test suite)
defaults:
  - submitit_local
timeout_min: 60
cpus_per_task: 1
