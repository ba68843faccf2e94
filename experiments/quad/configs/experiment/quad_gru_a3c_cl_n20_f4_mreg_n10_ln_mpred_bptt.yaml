# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred with bptt_window: 10: every update also
# back-propagates through the 10 steps before its 10-step rollout (same episode; the GRU is
# re-run over them from their stored state, BPTTWindow in navzoo/agents/a3c/worker.py), so a
# step's loss reaches the GRU's inputs 10-19 steps (1.0-1.9 s) back instead of 0-9. The updates
# stay n = 10 (n = 20 rollouts halve them). Why: in the failure table about half of the mover
# hits of every _mpred-based model come from the side, a mover seen and then out of view when it
# struck, which needs the GRU to carry it for a second or more, and truncation at the rollout
# boundary lets gradients shape that memory over 4.5 steps on average. No parameters added.
# The window (10: one rollout, the movers' "in view >= 1 s of the last 2 s" scale) was fixed
# before any run. Seeds 0-3 were fixed before any run (this commit); seeds 2 and 3 follow
# only if seeds 0 and 1 pool >= 0.75 at 5,000 (_mpred's same seeds: 0.75), seeds 4-9 only if
# seeds 0-3 pool >= 0.76.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred
name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_bptt
agent:
  model:
    bptt_window: 10
