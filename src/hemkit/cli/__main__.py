"""``python -m hemkit.cli``: the command line (same as the ``hemkit`` command)."""

import sys

from . import main

sys.exit(main())
