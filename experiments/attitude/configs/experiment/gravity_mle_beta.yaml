# @package _global_
# gravity_mle with the beta-NLL loss (Seitzer et al. 2022, beta = 0.5): the plain NLL's mean
# gradient is scaled by S^-1, so frames the network calls uncertain stop pulling the mean; in
# the 30- and 90-epoch runs plain MLE lost to regression in roll even before rejection.
name: gravity_mle_beta
defaults:
  - gravity_mle
agent:
  model:
    nll_beta: 0.5
