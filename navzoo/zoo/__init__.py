"""Entry points: the demo now; hydra train / evaluate / leaderboard later."""
