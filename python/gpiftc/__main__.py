"""`python -m gpiftc …` runs the command-line interface, the same as the `gpiftc` script."""

import sys

from .cli import main

sys.exit(main())
