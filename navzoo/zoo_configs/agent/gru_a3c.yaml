# GRU-A3C (docs/papers/quad_gru_a3c.md): asynchronous CPU workers, GRU(256) core, shared Adam
defaults:  # typed by navzoo.zoo.schema
  - /schema/agent/gru_a3c@_here_
  - _self_
name: gru_a3c
kind: a3c                 # trained by navzoo.zoo.train_a3c, not by SB3
total_episodes: 5000
model:
  _target_: navzoo.agents.a3c.GRUA3C
  n_workers: 2
  n_steps: 5
  gamma: 0.99
  learning_rate: 0.0001
  lr_schedule: constant   # or linear: annealed to lr_final over the episode budget (Mnih et al. 2016: to 0)
  lr_final: 0.0           # where the linear schedule ends
  entropy_coef: 0.001     # weight of the entropy bonus in the A3C loss
  value_coef: 0.5
  max_grad_norm: 40.0
  reward_scale: 0.01      # the critic learns returns / 100 (rewards of +-200)
  gae_lambda: 1.0         # 1: plain n-step advantages (Mnih et al. 2016); < 1: GAE (Schulman et al. 2016)
  value_loss: mse         # or huber: linear beyond |R - V| = 1 (scaled units)
  hidden_size: 256
  init_log_std: -0.5
  separate_critic: false  # true: the critic gets its own conv / dense / GRU trunk
  normalize_vector: false # true: running mean / std standardisation of the state vector (VecNormalize-style)
  distribution: gaussian  # or beta: a Beta policy on the action box (Chou et al. 2017), no clipping
  depth_prediction: 0     # p > 0: auxiliary head predicting the next depth image min-pooled over p x p cells
  depth_coef: 1.0         # weight of that head's squared error in the loss
  layer_norm: false       # true: LayerNorm on the conv and state branches before their last ReLU
  mover_prediction: 0     # k > 0: auxiliary head predicting the first k movers' next state (env info['movers'])
  mover_coef: 1.0         # weight of that head's squared error in the loss
  mover_columns: 0        # p > 0: auxiliary head predicting the movers' share of each p-column strip (env info['mover_columns'])
  mover_columns_coef: 1.0 # weight of that head's squared error in the loss
  privileged_critic: 0    # k > 0: the critic (only) also reads the first k movers' true state (env info['movers'])
  encoder: conv3          # or a3c: conv, conv, dense 256 (Mnih et al. 2016) in place of the third conv layer
  weight_averaging: 0.0   # beta > 0: also evaluate an EMA of the weights, one step per episode (horizon ~1/(1-beta))
  mean_reg: 0.0           # > 0: penalty on the Gaussian mean's pre-tanh activation (SAC's 1e-3), against saturation
  log_std_boost: 0.0      # > 0: extra exploration log-std at the start, falling linearly to 0 at
  log_std_boost_episodes: 0 # this episode
  exploration_std: 0.0    # > 0: a fixed std replaces the learned one, falling linearly to
  exploration_std_final: null # this over the budget (null: constant); the learned log-std is unused
  bptt_window: 0          # k > 0: also back-propagate through the k steps before each rollout (same episode)
  checkpoint_every: 250   # episodes
  snapshot_every: 0       # episodes; > 0 keeps snapshots/episodes_NNNNN.pt for model selection (benchmarks/quad_select.py)
curriculum: null          # e.g. {levels: [1, 2, 3, 4], promote: 0.75, demote: null, window: 100}
evaluation:               # the evaluator process: deterministic episodes on this level at each milestone
  level: 4
  episodes: 50
  milestones: [1000, 2000, 3000, 4000, 5000]
