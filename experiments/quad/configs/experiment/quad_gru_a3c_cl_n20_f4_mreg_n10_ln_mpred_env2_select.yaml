# @package _global_
# quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_env2 (the fixed env's baseline, 0.585 over seeds 0-3)
# with snapshots of the weights and their average every 250 episodes; training is unchanged
# (the trainer saves files, the workers never see them). Why: every column's per-seed milestones
# swing by 0.1-0.6 between 3,000, 4,000 and 5,000 episodes (e.g. _mpred seed 0: 0.48 / 0.12 /
# 0.70 at 2,000-4,000), so the model training ends with is a noisy draw from a policy that
# oscillates. Choosing among the models training produced, on courses of their own, is SB3's
# EvalCallback best_model; this column measures whether it lifts level-4 success.
# Rule, fixed in this commit before any run:
# - seeds 4 and 5 (new seeds, so their raw milestones are also two more samples of _env2);
# - candidates: the weights and the averaged weights of the snapshots at 2,500, 2,750, ...,
#   5,000 episodes (22 models); each flies the same 40 level-4 validation courses, seeds
#   8,000,000-8,000,039 (disjoint from the training seeds < 100,000, the milestones'
#   evaluation seeds 5,000,000-5,000,049, the final eval's 5,100,000+ and the failure table's
#   7,000,000+); the pick has the highest validation success, ties broken by the higher mean
#   return, then the later snapshot;
# - reported: the pick's success on the milestones' 50 evaluation courses (seeds 5,000,000+),
#   as "selected within 5,000 episodes", next to the same runs' raw and averaged milestones
#   (python benchmarks/quad_select.py --runs runs/<this name>/S);
# - seeds 6-9 follow (a later session) only if seeds 4 and 5 pool >= 0.72 selected.
defaults:
  - quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred

name: quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_env2_select
agent:
  model:
    snapshot_every: 250
