"""``python -m reports.cli``: the ``deltasens`` command."""

import sys

from . import main

sys.exit(main())
