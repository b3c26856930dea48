"""``python -m biped_hill.cli``: the ``biped-hill`` command."""

import sys

from . import main

sys.exit(main())
