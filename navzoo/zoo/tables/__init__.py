"""The paper tables, built from the result files under ``results/`` by ``navzoo leaderboard``.

``suites`` (success per cell with rliable intervals: the nav table, the quad level suites),
``quad`` (top-level success after N training episodes) and ``attitude`` (gravity CNN and
gyro-fusion errors); ``stats`` holds the interval estimates they share.
"""
