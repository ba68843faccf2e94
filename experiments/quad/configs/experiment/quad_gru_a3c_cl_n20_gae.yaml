# @package _global_
# quad_gru_a3c_cl_n20 with GAE(lambda = 0.95) advantages instead of plain 20-step ones
# (Schulman et al. 2016): lower-variance policy gradients over the long rollouts.
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_gae
agent:
  model:
    gae_lambda: 0.95
