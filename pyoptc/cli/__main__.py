"""``python -m pyoptc.cli``: the same as ``pyoptc`` (see pyoptc.cli); it only hands over, and must not hold any logic."""
import sys

from . import main

sys.exit(main())
