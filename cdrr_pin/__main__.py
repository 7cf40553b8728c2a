"""``python -m cdrr_pin`` runs the command-line interface."""

import sys

from cdrr_pin.cli import main

sys.exit(main())
