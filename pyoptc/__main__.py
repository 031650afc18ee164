"""``python -m pyoptc``: the ``pyoptc`` command (see pyoptc.cli); it only hands over, and must not hold any logic."""
import sys

from .cli import main

sys.exit(main())
