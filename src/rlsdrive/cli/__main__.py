"""``python -m rlsdrive.cli``."""

import sys

from rlsdrive.cli import main

sys.exit(main())
