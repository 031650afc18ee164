"""What an error message must say: ``all_of(...)`` (every fragment, a regex, somewhere in the message,
in any order, case-insensitive) and the alternatives a message may use for a kind of problem (not
finite, duplicate, missing, zero axis, wrong size, kinematic loop). Used by the bad-input tests of
every folder; it matches messages and must not call pyoptc.
"""
import re


def all_of(*fragments):
    """Case-insensitive regex: every fragment (itself a regex) occurs somewhere."""
    return "(?is)" + "".join(f"(?=.*(?:{f}))" for f in fragments)


def word(name):
    """Regex for an identifier appearing as a whole word (e.g. argument 'q')."""
    return rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])"


NAN_RE = r"nan|finite|not a number|float|double|malformed|numeric"


DUP_RE = r"duplicate|unique|already|more than once|twice|multiple|repeated|exists"


MISSING_RE = r"not found|missing|unknown|undefined|does not exist|doesn't exist|no such|no link|not defined"


ZERO_AXIS_RE = r"zero|0 0 0|norm|degenerate|null|length|magnitude"


SIZE_RE = r"size|length|shape|expect|element|entries"


# a kinematic loop / a link with two parent joints (a bare "unknown parent" is not enough:
# it misnames the problem, the parent exists)
CYCLE_RE = (r"cycle|loop|ancestor|two parent|multiple parent|more than one parent|"
            r"several parent|parents|second parent|already has a parent")
