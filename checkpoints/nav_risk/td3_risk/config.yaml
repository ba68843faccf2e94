seed: 0
run_root: runs
name: nav_td3_risk
resume: true
torch_threads: 1
curriculum:
- until: 0.1
  kwargs:
    num_obstacles: 0
- until: 0.3
  kwargs:
    obstacle_motion: static
env:
  id: DynamicObstacleNav-v0
  n_envs: 8
  kwargs:
    num_obstacles: 8
    obstacle_speed: 0.9
    obstacle_speed_jitter: 0.667
  vec_normalize: false
  normalize_kwargs:
    norm_obs: true
    norm_reward: true
agent:
  name: td3
  total_timesteps: 150000
  action_noise_sigma: 0.1
  model:
    _target_: stable_baselines3.TD3
    policy: MlpPolicy
    learning_rate: 0.001
    buffer_size: 300000
    learning_starts: 2000
    batch_size: 256
    gamma: 0.99
    tau: 0.005
    train_freq: 1
    gradient_steps: 2
    policy_delay: 2
    policy_kwargs:
      net_arch:
      - 256
      - 256
wrappers:
- _target_: navzoo.wrappers.CollisionProbability
  mode: laser
  k: 3
  risk_penalty: 0.0
- _target_: navzoo.wrappers.Passability
  mode: laser
  num_sectors: 5
  horizon: 2.0
  heading_reward: 0.0
callbacks:
  eval_freq: 20000
  n_eval_episodes: 20
  eval_seed: 5000000
  checkpoint_freq: 20000
  keep_checkpoints: 2
  final_eval_episodes: 50
  progress_bar: true
  log_window: 100
