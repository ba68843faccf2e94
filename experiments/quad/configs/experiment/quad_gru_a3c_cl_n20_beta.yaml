# @package _global_
# quad_gru_a3c_cl_n20 with a Beta policy on the action box (Chou et al. 2017) instead of the
# tanh-mean Gaussian. Why: every variant so far collapses on some seed into the
# minimum-speed policy (forward action -0.95 to -1.00 on inspected level-4 courses), where
# the Gaussian's tanh mean is saturated (1 - tanh^2 ~ 0.06 of the gradient gets through)
# and about half its samples are clipped to the same -1 speed, so the policy gradient
# credits log-probabilities of actions the env never saw. The Beta lives on the box:
# nothing is clipped, its spread is state-dependent, and its gradients stay well
# conditioned near the bounds.
defaults:
  - quad_gru_a3c_cl_n20
name: quad_gru_a3c_cl_n20_beta
agent:
  model:
    distribution: beta
