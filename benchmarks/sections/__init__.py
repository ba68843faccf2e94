"""The sections of ``benchmarks/throughput.py``: ``env``, ``estimators``, ``training``, ``slam``, ``explore``
(in that order).

Each section module has ``TITLE``, ``DEFAULTS`` and ``QUICK`` (its settings), ``tasks(settings)``
(the names of its measurements, for the progress bar) and ``run(settings, bar)``, which returns
``(rows, extra, notes)``; modules that measure in child processes also have ``CHILDREN``, the
bodies ``throughput.py --child KIND PARAMS`` runs. ``common`` has the rows, reports and children.
"""

from . import env, estimators, explore, slam, training

SECTIONS = {"env": env, "estimators": estimators, "training": training, "slam": slam, "explore": explore}
CHILDREN = {**env.CHILDREN, **training.CHILDREN}

__all__ = ["SECTIONS", "CHILDREN"]
