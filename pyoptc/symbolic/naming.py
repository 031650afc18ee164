"""Valid casadi.Function names from robot names.

CasADi accepts a Function name only if it starts with a letter, has nothing but letters, digits
and single underscores (no ``__``). Link and joint names in real URDFs break that ("link_1.0",
"hand::palm", "2nd link", "a__b"). :func:`function_name` maps any name to a valid one, stably:
a name that is already valid is kept; any other is reduced to its letters and digits joined by
single underscores, with a short hash of the original appended so that two different names never
collide (generated C code needs unique names). The real name belongs in the Function's
documentation and in every message; this one is only an identifier.
"""

from __future__ import annotations

import hashlib
import re

_VALID = re.compile(r"[A-Za-z](?:[A-Za-z0-9]|_(?!_))*\Z")


def function_name(*parts: str) -> str:
    """A valid casadi.Function name for the parts joined by "_" (e.g. ("frame_pose", "link_1.0")).

    >>> function_name("frame_pose", "tool0")
    'frame_pose_tool0'
    >>> function_name("frame_pose", "link_1.0")  # doctest: +ELLIPSIS
    'frame_pose_link_1_0_...'
    """
    text = "_".join(str(p) for p in parts)
    if _VALID.match(text):
        return text
    words = re.findall(r"[A-Za-z0-9]+", text)
    base = "_".join(words) or "f"
    if not base[0].isalpha():
        base = "n" + base
    return f"{base}_{hashlib.sha1(text.encode('utf-8')).hexdigest()[:8]}"
