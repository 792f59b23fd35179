"""python -m graspd <command>: the same commands as graspd_cli."""

import sys

from ._cli import main

sys.exit(main())
