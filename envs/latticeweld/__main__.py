"""``python -m latticeweld``: the same command line as ``latticeweld``."""

import sys

from .cli import main

sys.exit(main())
