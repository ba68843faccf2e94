# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg with learning rate 3e-4 instead of 2e-4, still annealed
# linearly to 0 over the 5,000 episodes. Why: the same reading as _f4_mreg_n10 (the
# level-4 phase looks short of learning: training success climbs about 0.1 per 500-1,000
# episodes there), tested through the step size instead of the number of steps, at the
# same compute per episode. With Adam each update moves a weight by about the learning
# rate, so 3e-4 gives 1.5x the movement per update. The constant 2e-4 run learned level 4
# fastest of its time (0.48 at 4,000) before it collapsed; the linear decay is kept
# against that collapse. The value was set before the run, not tuned.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg
name: quad_gru_a3c_cl_n20_f4_mreg_lr3
agent:
  model:
    learning_rate: 0.0003
