"""Edits of URDF text: the one place pyoptc changes a robot description as XML before it is loaded
(a payload fixed to a link, for studies; one link's mass scaled, for showing that a cross-check
notices). Each edit parses the text, changes it and returns new text, raising ValueError naming the
link that is missing; loading and checking the result is ``Model.from_urdf``'s job. Text in, text
out: this module must not load a model, read files other than the one it is given (bounded:
pyoptc._files), or import anything else of pyoptc.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from .._files import read_text


def urdf_text(urdf) -> str:
    """The XML of ``urdf``: the text itself when it holds a ``<robot`` element, else the file at that path."""
    text = str(urdf)
    if "<robot" in text:
        return text
    return read_text(text, "URDF")  # (a regular file of at most 64 MiB)


def _links(root) -> dict:
    return {e.get("name"): e for e in root.findall("link")}


def with_payload(urdf: str, link: str, mass: float, com=(0.0, 0.0, 0.0), inertia=None, name: str = "payload") -> str:
    """URDF text with a link ``name`` of ``mass`` [kg] (com (3,) [m] in the frame of ``link``, inertia
    (3, 3) [kg m^2] about the com, default 0) fixed to ``link``. ValueError if ``link`` is not a link,
    ``name`` already is one, or the mass is negative or not finite."""
    root = ET.fromstring(urdf_text(urdf))
    links = _links(root)
    if link not in links:
        raise ValueError(f"payload: no link {link!r} in the URDF")
    if name in links:
        raise ValueError(f"payload: the URDF already has a link named {name!r}")
    mass = float(mass)
    if not (np.isfinite(mass) and mass >= 0):
        raise ValueError(f"payload: mass must be finite and >= 0, got {mass}")
    c = np.asarray(com, dtype=float).reshape(3)
    I = np.zeros((3, 3)) if inertia is None else np.asarray(inertia, dtype=float).reshape(3, 3)
    body = ET.SubElement(root, "link", name=name)
    inertial = ET.SubElement(body, "inertial")
    ET.SubElement(inertial, "origin", xyz=" ".join(repr(float(x)) for x in c), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=repr(mass))
    ET.SubElement(inertial, "inertia", **{f"i{a}{b}": repr(float(I[i, j])) for i, a in enumerate("xyz")
                                          for j, b in enumerate("xyz") if j >= i})
    joint = ET.SubElement(root, "joint", name=f"{link}_to_{name}", type="fixed")
    ET.SubElement(joint, "parent", link=link)
    ET.SubElement(joint, "child", link=name)
    return ET.tostring(root, encoding="unicode")


def with_link_mass_scaled(urdf: str, link: str, factor: float) -> str:
    """URDF text with the ``<inertial><mass>`` of ``link`` multiplied by ``factor`` (its inertia tensor
    unchanged). ValueError if there is no such link or it has no mass."""
    root = ET.fromstring(urdf_text(urdf))
    element = next((e for e in root.findall("link") if e.get("name") == link), None)
    if element is None:
        raise ValueError(f"unknown link {link!r}")
    mass = element.find("inertial/mass")
    if mass is None:
        raise ValueError(f"link {link!r} has no <inertial><mass>")
    mass.set("value", repr(float(mass.get("value")) * factor))
    return ET.tostring(root, encoding="unicode")
