# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg with the clearance term r_c (Eqs. 4-5) starting at 1.5 m of
# central-window depth instead of 0.5 m, at 5 instead of 20 per metre. Why: the paper's
# 50 cm threshold goes with its slow forward speed (0.05-0.25 units); at our 10x speed
# scale (0.5-2.5 m/s, ~0.2 m per control step) the term is a second crash penalty, not a
# warning: with _f4_mreg seed 0's final model on 20 level-4 courses (seeds 7,000,000+) it
# was non-zero on 2.2 % of the steps and, before 9 collisions, on 0, 2, 0, 0, 3, 4, 0, 0, 2
# consecutive steps. At 1.5 m (0.6 s at top speed) the same model's 10 first courses had
# it on 34 % of the steps; the slope 5 keeps its mean (-0.9 per step at that rate, -3.6
# at slope 20) near the step cost, so the goal (+200) and progress (+180) still dominate
# an episode. Both numbers were set before the run, from that one model, not tuned.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg
name: quad_gru_a3c_cl_n20_f4_mreg_clear
env:
  kwargs:
    clearance_threshold: 1.5
    clearance_scale: 5.0
