"""``python -m drake_energy.cli``: the ``drake-energy`` command."""

import sys

from . import main

sys.exit(main())
