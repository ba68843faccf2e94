# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln (the best column) with an auxiliary task: predict the
# next step's relative position and velocity of the three movers along the course from the
# GRU's output and the action (mover_prediction: 3, targets from the env's info['movers'],
# info_movers: 3; a training signal only, the policy sees the paper's observation). Why:
# movers end 0.18-0.27 of the best models' level-4 episodes, nearly all seen in the last
# 2 s and about half hit from the side; the mover-clearance reward (_mclear) did not reduce
# them, and the whole-image next-depth task (_n20_depth) stalled level 1, where this head
# has no target (levels 1-3 have no movers). mover_coef 0.2, fixed before any run from
# trunk-gradient norms on 30 level-4 rollouts (10 steps, episode seeds from 7,900,000) with
# an untrained head: on the trained _n10_ln seed 5 model the mover loss's trunk gradient is
# 12.5 x coef against the A3C loss's 8.1 (medians), on a fresh model 32 x coef against 12,
# so at 0.2 it is ~30-50 % of the A3C gradient when level 4 starts and falls as the head learns.
# weight_averaging 0.995 (added after seeds 0-5, which ran without it): the trainer also keeps
# an EMA of the weights, one step per finished episode (horizon ~200 episodes, ~2,000 shared
# updates at n = 10), and every milestone is played with it too (Nikishin et al. 2018's
# weight averaging for A2C). It does not change training, so the raw evaluations of later
# seeds are this column's as before; the averaged ones are tabled as ..._mpred_averaged.
# 0.995 was fixed before any run with it: a fifth of the 1,000-episode milestone spacing,
# so the average lags the weights by about 200 episodes while the policy is still improving.
# Seeds with it, fixed before any of their 5,000 results: 6 and 7, then 8 and 9 (run in that
# order when the session clock leaves room for a whole pair); all are reported, raw and averaged.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
env:
  kwargs:
    info_movers: 3
agent:
  model:
    mover_prediction: 3
    mover_coef: 0.2
    weight_averaging: 0.995
