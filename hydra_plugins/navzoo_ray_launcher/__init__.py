"""navzoo's hydra launcher on Ray: ``hydra/launcher=navzoo_ray`` (``pip install "navzoo[ray]"``).

hydra finds it by scanning the ``hydra_plugins`` namespace package; this module and
``ray_launcher`` stay free of heavy imports (hydra imports them for every app it starts),
``ray`` itself is imported in ``_core`` only when a sweep launches.
"""
