# evaluation during training, checkpoints and logging
defaults:  # typed by navzoo.zoo.schema
  - /schema/callbacks/callbacks@_here_
  - _self_
eval_freq: 20000          # env steps between evaluations
n_eval_episodes: 20
eval_seed: 5000000        # evaluation episodes use seeds from here on (disjoint from training seeds)
checkpoint_freq: 20000    # env steps between checkpoints
keep_checkpoints: 2
final_eval_episodes: 50
progress_bar: true
log_window: 100           # episodes in the windowed success / collision rates
# further SB3 callbacks, each {_target_: dotted.class, ...keywords} (SB3 trainer only); wrappers=slam adds
# navzoo.callbacks.SlamMetricsCallback (slam/pose_rmse, slam/heading_rmse, slam/ospa in TensorBoard)
extra: []
