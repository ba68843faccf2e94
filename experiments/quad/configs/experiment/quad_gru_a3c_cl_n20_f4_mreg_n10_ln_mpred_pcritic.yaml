# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred (the best pooled column) with an asymmetric critic
# (privileged_critic: 3): the value head also reads the current state's true rows of the
# first three movers along the course (env info['movers'], already on for the mover head),
# V = v(f) + u([f, m]) with u's output layer starting at 0. The actor still sees only the
# paper's observation, so evaluation is unchanged (Pinto et al. 2018; a history-and-state
# critic, which Baisero and Amato 2022 show keeps the policy gradient unbiased). Why: movers
# end most of _mpred's failed level-4 episodes (0.12-0.26 of its failure-table episodes
# against 0.03-0.09 for static obstacles), every single-knob change on the actor's side
# (more images, a wider camera, a mover-clearance reward, mover heads) left that rate
# where it was, and the critic's n-step advantages cannot tell a state about to end in a
# -200 mover hit from one that is not when the critic cannot see where the mover goes.
# Levels 1-3 have no movers (their rows are zeros), so the curriculum's first levels are
# trained as before. Nothing else changes (weight_averaging stays: it does not change
# training). Seeds fixed before any run: 0 and 1 (one per core), then 2 if the session
# clock leaves room for a whole run; all that finish are reported.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_pcritic
agent:
  model:
    privileged_critic: 3
