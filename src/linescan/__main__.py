"""``python -m linescan``: the command line (:func:`linescan.cli.main`)."""

import sys

try:
    from linescan.cli import main
except KeyboardInterrupt:  # Ctrl-C while the command line loads: no traceback
    sys.exit(130)

sys.exit(main())
