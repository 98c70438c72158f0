"""``python -m trackdeg``: the command-line interface (:func:`trackdeg.cli.main`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
