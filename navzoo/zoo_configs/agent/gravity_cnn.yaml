# Gravity CNN (the attitude paper's network, MLE or regression head), trained by navzoo.zoo.trainers.supervised
defaults:  # typed by navzoo.zoo.schema
  - /schema/agent/gravity_cnn@_here_
  - _self_
name: gravity_cnn
kind: gravity_cnn
model:                     # navzoo.estimators.attitude.gravity_net.GravityNet keywords
  head: mle                # mle (mean + Cholesky covariance, NLL) or regression (MSE)
  width: 32
  hidden: 256
  dropout: 0.1
  nll_beta: 0.0            # 0: the spec's NLL; > 0: beta-NLL (Seitzer et al. 2022), mle head only
  faithful: false          # true: mean by MSE, covariance by NLL on detached features (Stirn et al. 2023)
epochs: 30
batch_size: 128
learning_rate: 0.001       # from scratch; the paper fine-tunes an ImageNet VGG16 at 1e-5 / 1e-4
weight_decay: 0.0
max_grad_norm: 5.0
augmentation:              # spec: flip (negate y), in-plane rotation +-10 deg, pitch homography +-10 deg
  enabled: true
  flip_p: 0.5
  max_roll_deg: 10.0
  max_pitch_deg: 10.0
  fov_deg: 70.0            # the env's camera
rejection:
  threshold: 1.0e-4        # sqrt(S00 S11 S22) above this is rejected (paper, offline)
  keep: null               # or a fraction: the threshold becomes the validation quantile keeping it
data:
  root: data/gravity
  sizes: {train: 10000, val: 1000, test: 1000}   # paper: 10,000 training and 1,000 test images
  seeds: {train: 0, val: 1, test: 2}              # dataset seeds: disjoint towns and poses
