"""``python -m aehrl_core``: the ``aehrl`` command."""

import sys

from aehrl_core.cli import main

sys.exit(main())
