"""Deprecated: the floating base is :mod:`pyoptc.ocp.floating_base` (its quaternion arithmetic
:mod:`pyoptc.ocp.rotations`). This module only re-exports them and warns; it must not grow
anything of its own."""
import warnings

from .floating_base import *  # noqa: F401,F403
from .floating_base import BASE_Q_NAMES, BASE_V_NAMES, Layout, coordinate_names  # noqa: F401
from .rotations import *  # noqa: F401,F403

warnings.warn("pyoptc.ocp.base is now pyoptc.ocp.floating_base (quaternions: pyoptc.ocp.rotations)",
              DeprecationWarning, stacklevel=2)
