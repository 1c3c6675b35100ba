"""``python -m antroute``: the same as the ``antroute`` command (and ``python -m antroute.cli``)."""

import sys

from antroute.cli import main

if __name__ == "__main__":
    sys.exit(main())
