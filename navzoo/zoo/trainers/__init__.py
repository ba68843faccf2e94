"""The trainers of ``navzoo train``, one per ``agent.kind``: ``sb3`` (the default), ``a3c``, ``supervised``.

Each has a ``run_*_training(cfg)`` that trains (or resumes) the run ``cfg`` describes in its
run folder (``navzoo.zoo.runs``) and returns the final evaluation; ``navzoo.zoo.train``
dispatches to them.
"""
