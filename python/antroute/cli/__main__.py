"""``python -m antroute.cli``: the same as the ``antroute`` command.
Runs `antroute.cli.main` and exits with its code."""

import sys

from antroute.cli import main

if __name__ == "__main__":
    sys.exit(main())
