"""Estimators: plain Python objects with no Gymnasium dependency (tracking, risk, SLAM, mapping, attitude)."""
