import sys

from aehrl_core.cli import main

sys.exit(main())
