# @package _global_
# Gymnasium wrappers applied to every training env, outermost last. Each entry is
# {_target_: dotted.path, ...kwargs}; with a native vector env they must be vector wrappers.
wrappers: []
