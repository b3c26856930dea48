"""``python -m biped_hill``: the ``biped-hill`` command."""

import sys

from .cli import main

sys.exit(main())
