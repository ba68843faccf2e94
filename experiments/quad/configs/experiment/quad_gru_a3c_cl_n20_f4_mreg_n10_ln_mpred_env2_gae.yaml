# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_env2 (the fixed env's baseline: seeds 0-5 end at
# 0.56 / 0.78 / 0.34 / 0.66 / 0.66 / 0.62, pooled 0.60) with GAE(lambda = 0.95) advantages and
# TD(lambda) value targets over each 10-step rollout (Schulman et al. 2016, Eq. 16; PPO's and
# SB3's on-policy default lambda) in place of plain 10-step ones. Why: the budget counts
# episodes, so the level-4 phase is limited by how much each update learns, and every column's
# milestones swing by 0.1-0.6 between 3,000 and 5,000 episodes; GAE lowers the variance of the
# policy gradient at the cost of bias from the critic. The one earlier GAE run (_n20_gae, the
# 20-step, one-image config before the mean penalty, LayerNorm and 10-step rollouts) stuck on
# level 1, where that config's other variants (_n20_huber seed 1, _n20_critic, _n20_g995) stuck
# too; this lineage has reached level 2 on every seed (504-2,109 episodes on _env2), so GAE is
# measured here on it.
# Rule, fixed in this commit before any run:
# - seeds 0 and 1, one run per core, each to 5,000 episodes; compared with _env2's same seeds
#   (0.56 and 0.78, pooled 0.67 at 5,000), raw and averaged weights both reported;
# - seeds 2 and 3 (then 4-9) follow only if seeds 0 and 1 pool >= 0.72 (the issue's target,
#   raw weights) at 5,000.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred

name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_env2_gae
agent:
  model:
    gae_lambda: 0.95
