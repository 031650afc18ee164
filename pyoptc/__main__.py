"""``python -m pyoptc``: the ``pyoptc`` command (see pyoptc.cli)."""
import sys

from .cli import main

sys.exit(main())
