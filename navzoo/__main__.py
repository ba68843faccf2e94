"""``python -m navzoo``: the ``navzoo`` command."""

import sys

from navzoo.zoo.cli import main

sys.exit(main())
