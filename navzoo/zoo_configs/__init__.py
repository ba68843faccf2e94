"""Hydra config tree of navzoo train (package data; read with config_path="pkg://navzoo.zoo_configs").

Importing it (hydra does, to read the tree) registers the typed schemas of ``navzoo.zoo.schema``
in hydra's ConfigStore: the yaml files name them in their defaults lists (``schema/...``).
"""

from navzoo.zoo.schema import register

register()
