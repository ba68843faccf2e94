# @package _global_
# SLAM pose: the goal-distance and heading slots of the observation come from a PHD-SLAM estimate
# of the pose, with the env's poles as landmarks (12 of them, as in the nav_slam suite; another number:
# env.kwargs.num_poles=N), and the SLAM metric callback logs slam/pose_rmse, slam/heading_rmse and
# slam/ospa to TensorBoard.
#   navzoo train experiment=nav_risk/td3 wrappers=slam
#   navzoo train experiment=nav_risk/td3 wrappers=slam wrappers.0.pose_source=odometry
env:
  kwargs:
    num_poles: 12
wrappers:
  - _target_: navzoo.wrappers.SlamPose
    pose_source: slam      # slam | odometry | true
    detections: oracle     # oracle (poles in range, unoccluded, with P_D, noise, clutter) | laser (clusters)
    num_particles: 20
    transform: srckf       # srckf | ekf
    pose_spread: predictive  # predictive | none
    weighting: scan        # scan (the whole scan's PHD likelihood) | single_feature (Mullane's)
callbacks:
  extra:
    - _target_: navzoo.callbacks.SlamMetricsCallback
      log_freq: 1000
