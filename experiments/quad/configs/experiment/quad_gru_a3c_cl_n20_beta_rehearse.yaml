# @package _global_
# quad_gru_a3c_cl_n20_beta with top-level rehearsal: while the shared level is below 4,
# each episode is played on level 4 with probability 0.25 (ours, not the paper's). Why:
# the curriculum runs reach level 4 only after 2,300-2,700 of their 5,000 episodes, and
# their level-4 failures are collisions (walls with gaps, movers) that the lower levels
# never show; rehearsal gives the top level's worlds about a quarter of the first half of
# the budget while the promotions still follow the lower levels' success. 0.25 was chosen
# before any run, not tuned.
defaults:
  - quad_gru_a3c_cl_n20_beta
name: quad_gru_a3c_cl_n20_beta_rehearse
agent:
  curriculum:
    rehearse: 0.25
