"""``python -m hemkit``: the command line (same as the ``hemkit`` command)."""

import sys

from .cli import main

sys.exit(main())
