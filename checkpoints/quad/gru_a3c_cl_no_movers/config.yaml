seed: 4
run_root: runs
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_static
resume: true
torch_threads: 1
curriculum: []
env:
  id: QuadDepthAvoid-v1
  n_envs: 2
  kwargs:
    level: 1
    depth_frames: 4
    movers: false
  vec_normalize: true
  normalize_kwargs:
    norm_obs: false
    norm_reward: true
agent:
  name: gru_a3c
  kind: a3c
  total_episodes: 5000
  model:
    _target_: navzoo.agents.a3c.GRUA3C
    n_workers: 2
    n_steps: 10
    gamma: 0.99
    learning_rate: 0.0002
    lr_schedule: linear
    lr_final: 0.0
    entropy_coef: 0.001
    value_coef: 0.5
    max_grad_norm: 40.0
    reward_scale: 0.01
    gae_lambda: 1.0
    value_loss: mse
    hidden_size: 256
    init_log_std: -0.5
    separate_critic: false
    normalize_vector: false
    distribution: gaussian
    depth_prediction: 0
    depth_coef: 1.0
    layer_norm: true
    mover_prediction: 0
    mover_coef: 1.0
    mover_columns: 0
    mover_columns_coef: 1.0
    privileged_critic: 0
    encoder: conv3
    weight_averaging: 0.995
    mean_reg: 0.001
    log_std_boost: 0.0
    log_std_boost_episodes: 0
    exploration_std: 0.0
    exploration_std_final: null
    bptt_window: 0
    checkpoint_every: 250
    snapshot_every: 0
  curriculum:
    levels:
    - 1
    - 2
    - 3
    - 4
    promote: 0.75
    demote: null
    window: 100
  evaluation:
    level: 4
    episodes: 50
    milestones:
    - 1000
    - 2000
    - 3000
    - 4000
    - 5000
wrappers: []
callbacks:
  eval_freq: 20000
  n_eval_episodes: 20
  eval_seed: 5000000
  checkpoint_freq: 20000
  keep_checkpoints: 2
  final_eval_episodes: 50
  progress_bar: true
  log_window: 100
