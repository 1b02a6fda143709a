"""``python -m reports.cli``: the ``deltasens`` command."""

from ..console import finish
from . import main

finish(main())
