# @package _global_
# quad_gru_a3c_cl_n20 seeing the last 4 depth images (depth_frames: 4, 0.3 s; Mnih et al.
# 2015 stack 4 Atari frames). Why: on 100 level-4 courses (seeds 7,000,000-7,000,099) the
# pretrained quad_gru_a3c_cl_n20 model succeeds in 0.49 and collides in 0.51, and half of
# the collisions (0.26) are with movers; every mover it hit had been in the camera's view
# for at least 1 of the last 2 s. A single image shows where a mover is, not where it
# goes; stacked images let the encoder see the motion instead of leaving it to the GRU.
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_f4
env:
  kwargs:
    depth_frames: 4
