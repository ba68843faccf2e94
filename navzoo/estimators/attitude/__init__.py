"""Attitude estimators (docs/papers/attitude.md): gravity CNN with uncertainty, DGSphere, attitude EKF.

No Gymnasium import here: these are plain objects that wrappers and callbacks plug into envs.
"""
