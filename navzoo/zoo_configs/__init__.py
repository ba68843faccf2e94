"""Hydra config tree of navzoo train (package data; read with config_path="pkg://navzoo.zoo_configs")."""
