"""Exploration worlds (issue 57): seeded indoor layouts as wall segments plus a free raster.

``layouts`` holds the generator (``rooms``, ``office``, ``open``) and ``Layout``, which also
loads user maps. The ``ExploreRooms-v0`` env built on them is not registered yet.
"""
