# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_clear with a 120 degree camera instead of 90 (still 84 x 84,
# so 1.7x coarser per pixel at the centre; not the paper's camera), the clearance window
# shrunk from 40 to 23 px so that it still spans the central +-25.5 degrees. Why: on 100
# level-4 courses (seeds 7,000,000+) _f4_mreg_clear seed 0's final model succeeded in
# 0.66 and hit static obstacles in only 0.08, but movers in 0.25, and 21 of those 25 mover
# hits came from outside the 90 degree view (the mover had been in view for >= 10 of the
# last 20 steps in 23 of them). A wider view keeps a passing mover in the image longer;
# the run tells whether those hits are a field-of-view limit rather than a memory one.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_clear
name: quad_gru_a3c_cl_n20_f4_mreg_clear_fov120
env:
  kwargs:
    fov: 120.0
    clearance_window: 23
