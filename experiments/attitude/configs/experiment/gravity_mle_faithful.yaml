# @package _global_
# gravity_mle with "faithful" heteroscedastic training (Stirn et al., AISTATS 2023): the mean
# is fitted by the regression head's MSE, the covariance by the NLL with the mean and the
# shared trunk detached. Plain and beta-NLL MLE both lost to regression in roll before
# rejection (2.60 and 2.54 against 2.11 deg); this keeps the mean as good as regression's
# and asks whether the covariance still ranks frames well enough for rejection to help.
name: gravity_mle_faithful
defaults:
  - gravity_mle
agent:
  model:
    faithful: true
