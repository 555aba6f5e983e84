"""``python -m quadsym``: the command line."""

import sys

from quadsym.cli import main

sys.exit(main())
