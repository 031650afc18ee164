"""``python -m pyoptc.cli``: the same as ``pyoptc`` (see pyoptc.cli)."""
import sys

from . import main

sys.exit(main())
