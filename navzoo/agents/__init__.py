"""Agents: SB3 builders, A3C variants and classical planners, all with a ``predict`` API."""
