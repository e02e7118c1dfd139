"""``python -m aehrl_core.demo``: see :mod:`aehrl_core.demo.command`."""

import sys

from aehrl_core.demo.command import main

sys.exit(main())
