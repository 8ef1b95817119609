"""``python -m rlsdrive``: the ``rlsdrive`` command."""

import sys

from rlsdrive.cli import main

sys.exit(main())
