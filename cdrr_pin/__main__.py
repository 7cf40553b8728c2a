"""``python -m cdrr_pin`` runs the command-line interface."""

import sys

try:
    from cdrr_pin.cli import main
except KeyboardInterrupt:  # Ctrl-C while the library is still being imported
    print("cdrr-pin: interrupted", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
