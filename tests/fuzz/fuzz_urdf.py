"""Fuzz pyoptc.Model.from_urdf with atheris (coverage-guided, libFuzzer), then the algorithms
on every model that loads. Not part of the test suite; see tests/fuzz/README.md.

A mutation is structure-aware most of the time (the XML is parsed, one thing changed, written
back): a number replaced by a huge, tiny, negative, non-finite or malformed one; a name replaced
by an odd, empty, long or duplicate one; an element deleted, duplicated or moved under another
(nesting, loops, several roots); a joint type or axis changed; else libFuzzer's byte mutation.

What counts as a failure (libFuzzer writes the input to tests/fuzz/crashes/): a crash of the
process (segfault, abort, sanitizer report), an input running > 10 s, any exception other than
ValueError (URDFError is one) from loading or evaluating. A model that loads but whose dynamics
at a finite state are not finite (a silently wrong number) is written to tests/fuzz/nonfinite/
(a failure with FUZZ_NONFINITE=fail).
"""
import math
import os
import random
import sys
import warnings
import xml.etree.ElementTree as ET

import atheris

with atheris.instrument_imports(include=["pyoptc"]):
    import numpy as np
    import pyoptc

HUGE = ["1e308", "-1e308", "1.7976931348623157e308", "1e400", "-1e400", "1e154", "1e20", "-1e20"]
TINY = ["0", "-0", "1e-308", "5e-324", "-5e-324", "1e-20", "1e-12"]
ODD = ["nan", "NaN", "inf", "-inf", "", " ", "1 2", "0x10", "1e", "--1", "1,5", "+", "١", "1e999999"]
NAMES = ["a.b", "x__y", "hand::palm", "2nd link", "", " ", "a" * 5000, "é😀", "base", "<", "&amp;", "0"]
JOINT_TYPES = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "unknown", ""]


def _numbers(text, rng):
    parts = text.split()
    if not parts:
        return rng.choice(HUGE + TINY + ODD)
    k = rng.randrange(len(parts))
    choice = rng.random()
    if choice < 0.3:
        parts[k] = rng.choice(HUGE)
    elif choice < 0.55:
        parts[k] = rng.choice(TINY)
    elif choice < 0.75:
        parts[k] = rng.choice(ODD)
    else:
        try:
            parts[k] = repr(float(parts[k]) * rng.choice([-1, 10, 1e6, 1e-6, 1 + 1e-15, 1e150]))
        except ValueError:
            parts[k] = repr(rng.uniform(-1e3, 1e3))
    if rng.random() < 0.1:
        parts.append(rng.choice(["0", "1", "nan"]))  # one number too many
    elif rng.random() < 0.1 and len(parts) > 1:
        parts.pop()  # one too few
    return " ".join(parts)


def _mutate_tree(root, rng):
    elements = list(root.iter())
    element = rng.choice(elements)
    what = rng.randrange(9)
    if what <= 2 and element.attrib:  # a number (most attributes are numbers)
        key = rng.choice(list(element.attrib))
        element.set(key, _numbers(element.get(key), rng))
    elif what == 3:  # a name or a reference to one
        named = [e for e in elements if "name" in e.attrib or "link" in e.attrib]
        if named:
            e = rng.choice(named)
            key = "name" if "name" in e.attrib else "link"
            others = [x.get("name") for x in elements if x.get("name")]
            e.set(key, rng.choice(NAMES + others))
    elif what == 4 and element is not root:  # delete an element
        parent = next(p for p in root.iter() if element in list(p))
        parent.remove(element)
    elif what == 5 and element is not root:  # duplicate an element (maybe many times)
        parent = next(p for p in root.iter() if element in list(p))
        for _ in range(1 if rng.random() < 0.8 else rng.randrange(2, 50)):
            parent.append(ET.fromstring(ET.tostring(element)))
    elif what == 6 and element is not root and len(elements) > 2:  # move it under another (nesting)
        parent = next(p for p in root.iter() if element in list(p))
        target = rng.choice([e for e in elements if e is not element and element not in e.iter()] or [root])
        if element not in target.iter():
            parent.remove(element)
            target.append(element)
    elif what == 7:  # joint type or axis
        joints = root.findall("joint")
        if joints:
            j = rng.choice(joints)
            if rng.random() < 0.5:
                j.set("type", rng.choice(JOINT_TYPES))
            else:
                axis = j.find("axis")
                if axis is None:
                    axis = ET.SubElement(j, "axis")
                axis.set("xyz", rng.choice(["0 0 0", "1e-300 0 0", "nan 0 0", "1 1 1", "0 0 -1", "1e300 1e300 0"]))
    else:  # delete an attribute
        if element.attrib:
            del element.attrib[rng.choice(list(element.attrib))]
    return root


SEEDS = []  # the URDFs of the corpus folder (the C++ core is not instrumented, so libFuzzer's
# coverage sees little: a mutation starts over from a seed whenever its input is not a URDF any more)


def _seeds():
    if not SEEDS:
        folders = [a for a in sys.argv[1:] if not a.startswith("-") and os.path.isdir(a)]
        for folder in folders + [os.path.join(os.path.dirname(__file__), "seeds")]:
            for name in sorted(os.listdir(folder)):
                if name.endswith(".urdf"):
                    with open(os.path.join(folder, name), "rb") as f:
                        SEEDS.append(f.read())
    return SEEDS


def custom_mutator(data, max_size, seed):
    rng = random.Random(seed)
    if b"<robot" not in data or rng.random() < 0.2:
        data = rng.choice(_seeds())
    if rng.random() < 0.85:
        try:
            root = ET.fromstring(data.decode("utf-8"))
            for _ in range(1 if rng.random() < 0.5 else rng.randrange(2, 9)):
                root = _mutate_tree(root, rng)
            out = ET.tostring(root, encoding="unicode").encode("utf-8")
            if len(out) <= max_size:
                return out
        except Exception:  # (not XML any more: mutate the bytes)
            pass
    return atheris.Mutate(data, max_size)


def _finite_state(model, rng):
    lo = np.nan_to_num(model.lower_position_limit, neginf=-3.0, posinf=3.0)
    hi = np.nan_to_num(model.upper_position_limit, neginf=-3.0, posinf=3.0)
    q = lo + (hi - lo) * rng.random(model.nq)
    if model.floating_base:
        q[3:7] = [0.0, 0.0, 0.0, 1.0]
    return q, 0.1 * np.ones(model.nv)


NONFINITE = os.environ.get("FUZZ_NONFINITE_DIR", os.path.join(os.path.dirname(__file__), "nonfinite"))


def check(text, floating_base):
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model = pyoptc.Model.from_urdf(text, floating_base=floating_base)
    except ValueError:
        return
    rng = np.random.default_rng(0)
    q, v = _finite_state(model, rng)
    outputs = []
    try:  # (ValueError: a refusal with a message, e.g. a singular mass matrix)
        tau = pyoptc.rnea(model, q, v, v)
        outputs += [tau, pyoptc.crba(model, q), pyoptc.gravity(model, q), pyoptc.kinetic_energy(model, q, v),
                    pyoptc.potential_energy(model, q), pyoptc.center_of_mass(model, q)]
        for frame in model.frame_names[:5]:
            outputs += [pyoptc.frame_pose(model, q, frame), pyoptc.frame_jacobian(model, q, frame)]
        outputs.append(pyoptc.aba(model, q, v, tau))
        if model.nv < 50:
            outputs.append(pyoptc.simulate(model, q, v, dt=1e-3, steps=2).q)
    except ValueError:
        pass
    if not all(np.all(np.isfinite(x)) for x in outputs):
        # Silently non-finite (the model should have been refused): kept for a look, or a failure.
        if os.environ.get("FUZZ_NONFINITE") == "fail":
            raise RuntimeError("a model that loads gives non-finite dynamics at a finite state")
        os.makedirs(NONFINITE, exist_ok=True)
        name = f"{abs(hash(text)):016x}.urdf"
        with open(os.path.join(NONFINITE, name), "w") as f:
            f.write(text)


def TestOneInput(data):
    text = data.decode("utf-8", "replace")
    if "<" not in text:  # (a path: from_urdf would open a file)
        return
    check(text, floating_base=len(data) % 2 == 1)


def main():
    atheris.instrument_func(check)  # (a few features: refused / loaded / evaluated / refused later)
    atheris.Setup(sys.argv, TestOneInput, custom_mutator=custom_mutator)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
