"""``python -m checker CERT...`` (see :mod:`checker.command`)."""

import sys

from .command import main

sys.exit(main())
