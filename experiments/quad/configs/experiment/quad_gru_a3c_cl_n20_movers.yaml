# @package _global_
# Privileged upper bound, not the paper's agent: quad_gru_a3c_cl_n20 with the 3 nearest
# movers' relative positions and velocities in the state (observe_movers: 3). Why: half of
# the level-4 collisions are with movers that had been in view (quad_failures.md); if the
# policy flies near 0.72 when told where they are and where they go, the gap is in seeing
# them; if not, it is in learning to dodge them.
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_movers
env:
  kwargs:
    observe_movers: 3
