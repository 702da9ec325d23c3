"""`python -m steepland` is the `steepland` command."""

import sys

from .commands.cli import main

sys.exit(main())
