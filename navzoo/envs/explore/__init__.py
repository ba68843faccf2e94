"""Exploration worlds (issue 57): ExploreRooms-v0 on seeded indoor layouts.

``layouts`` holds the generator (``rooms``, ``office``, ``open``) and ``Layout``, which also
loads user maps; ``sensors`` the depth wedges and the seen raster; ``env`` the Gymnasium env.
"""
