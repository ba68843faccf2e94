# @package _global_
# quad_gru_a3c_cl_n20 promoted at 60 % training success (window 100) instead of 75 %. Why:
# on the n20 curriculum training curves the noisy training policy plateaued at 0.55-0.72 on
# level 3 for 700-1,100 episodes (std seed 0: episodes 1,500-2,650) and sat at 0.25-0.45 on
# level 1 for ~800, so the curriculum runs reached level 4 only at 1,800-2,800 episodes,
# while the run trained on level 4 from the start was at 0.3-0.47 training success by then.
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_p60
agent:
  curriculum:
    promote: 0.6
