seed: 0
run_root: runs
name: gravity_mle_faithful
resume: true
torch_threads: 1
curriculum: []
env:
  id: GravityFromImage-v0
  n_envs: 1
  kwargs:
    image_size: 64
agent:
  name: gravity_cnn
  kind: gravity_cnn
  model:
    head: mle
    width: 32
    hidden: 256
    dropout: 0.1
    nll_beta: 0.0
    faithful: true
  epochs: 30
  batch_size: 128
  learning_rate: 0.001
  weight_decay: 0.0
  max_grad_norm: 5.0
  augmentation:
    enabled: true
    flip_p: 0.5
    max_roll_deg: 10.0
    max_pitch_deg: 10.0
    fov_deg: 70.0
  rejection:
    threshold: 0.0001
    keep: null
  data:
    root: data/gravity
    sizes:
      train: 10000
      val: 1000
      test: 1000
    seeds:
      train: 0
      val: 1
      test: 2
wrappers: []
callbacks:
  eval_freq: 20000
  n_eval_episodes: 20
  eval_seed: 5000000
  checkpoint_freq: 20000
  keep_checkpoints: 2
  final_eval_episodes: 50
  progress_bar: false
  log_window: 100
