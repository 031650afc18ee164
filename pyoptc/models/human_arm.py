"""A 7-DOF human upper limb (shoulder 3, elbow 1, forearm 1, wrist 2) built without a file, with
ModelBuilder from the published segment tables below; it builds the model and must not evaluate
dynamics.

Segment parameters: de Leva, "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters",
J. Biomechanics 29(9):1223-1230, 1996, Table 4 (adjusted parameters; lengths between joint centres:
upper arm SJC-EJC, forearm EJC-WJC, hand WJC-MET3 (third metacarpale); CoM position and radii of
gyration in % of the segment length, CoM measured from the proximal joint centre; masses in % of
body mass). Reference subjects: males 1.741 m / 73.0 kg, females 1.735 m / 61.9 kg.

Scaling (geometric similarity): segment length L = L_ref * height / stature_ref, mass
m = fraction * body mass, CoM = pct * L, inertia I = m (r L)^2: lengths scale with height, masses
with body mass, inertias with mass * height^2.

Joint ranges of motion: American Academy of Orthopaedic Surgeons, "Joint Motion: Method of
Measuring and Recording" (1965), as tabulated in Norkin & White, "Measurement of Joint Motion",
F. A. Davis: shoulder flexion 180, extension 60, abduction 180, internal rotation 70, external
rotation 90; elbow flexion 150; forearm pronation 80, supination 80 (from the mid-position);
wrist flexion 80, extension 70, radial deviation 20, ulnar deviation 30 (degrees). The AAOS
table has no shoulder adduction beyond the neutral: 45 degrees (across the front of the body)
from Kapandji, "The Physiology of the Joints", vol. 1.

Zero pose and axes (world: x forward, y to the subject's left, z up; gravity -z; the root frame
"thorax" sits at the shoulder joint centre): at q = 0 the arm hangs along -z, elbow extended,
forearm in mid-position (thumb forward, palm facing the body), wrist straight. Every joint angle
is positive in the anatomical direction named first, for either side:
  shoulder_flexion   (+ flexion: hand forward and up;  - extension)
  shoulder_abduction (+ abduction: arm out to the side; - adduction)
  shoulder_rotation  (+ internal rotation;              - external)
  elbow_flexion      (+ flexion)
  forearm_pronation  (+ pronation;                      - supination)
  wrist_flexion      (+ flexion, towards the palm;      - extension)
  wrist_deviation    (+ radial deviation, towards the thumb; - ulnar)
The joint axes are the body-fixed axes of the link before rotation (a flexion-abduction-rotation
sequence at the shoulder by default, singular at 90 degrees of abduction; shoulder=
"abduction_flexion_rotation" puts abduction first, singular at 90 degrees of flexion).
Frames: thorax, shoulder (upper-arm frame at the shoulder centre), elbow, wrist (at the joint
centres, moving with the distal segment), hand (at the hand's centre of mass, a grip point) and,
with payload > 0, "payload" (a point mass at the hand frame, e.g. a 0.5 kg cup).
"""
from __future__ import annotations

import numpy as np

from .._core import Model, ModelBuilder

# de Leva 1996, Table 4: mass [% body mass], length [mm], CoM [% of length from the proximal
# joint], radii of gyration [% of length] about the sagittal, transverse and longitudinal axes.
DE_LEVA_1996 = {
    "male": {
        "stature": 1.741, "body_mass": 73.0,
        "upper_arm": {"mass": 2.71, "length": 281.7, "com": 57.72, "r_sag": 28.5, "r_trans": 26.9, "r_long": 15.8},
        "forearm": {"mass": 1.62, "length": 268.9, "com": 45.74, "r_sag": 27.6, "r_trans": 26.5, "r_long": 12.1},
        "hand": {"mass": 0.61, "length": 86.2, "com": 79.00, "r_sag": 62.8, "r_trans": 51.3, "r_long": 40.1},
    },
    "female": {
        "stature": 1.735, "body_mass": 61.9,
        "upper_arm": {"mass": 2.55, "length": 275.1, "com": 57.54, "r_sag": 27.8, "r_trans": 26.0, "r_long": 14.8},
        "forearm": {"mass": 1.38, "length": 264.3, "com": 45.59, "r_sag": 26.1, "r_trans": 25.7, "r_long": 9.4},
        "hand": {"mass": 0.56, "length": 78.0, "com": 74.74, "r_sag": 53.1, "r_trans": 45.4, "r_long": 33.5},
    },
}

# Ranges of motion [deg] (see the module docstring): (negative direction, positive direction).
RANGE_OF_MOTION_DEG = {
    "shoulder_flexion": (-60.0, 180.0),    # extension 60, flexion 180 (AAOS)
    "shoulder_abduction": (-45.0, 180.0),  # adduction 45 (Kapandji), abduction 180 (AAOS)
    "shoulder_rotation": (-90.0, 70.0),    # external 90, internal 70 (AAOS)
    "elbow_flexion": (0.0, 150.0),         # AAOS
    "forearm_pronation": (-80.0, 80.0),    # supination 80, pronation 80 (AAOS)
    "wrist_flexion": (-70.0, 80.0),        # extension 70, flexion 80 (AAOS)
    "wrist_deviation": (-30.0, 20.0),      # ulnar 30, radial 20 (AAOS)
}

SEGMENTS = ("upper_arm", "forearm", "hand")


def segment_parameters(height: float = 1.75, mass: float = 75.0, sex: str = "male") -> dict:
    """{segment: {"mass" [kg], "length" [m], "com" [m from the proximal joint], "inertia" (3,)
    principal moments about the CoM [kg m^2] (sagittal, transverse, longitudinal axes)}} from
    de Leva 1996 Table 4, scaled to `height` [m] and body `mass` [kg]."""
    if sex not in DE_LEVA_1996:
        raise ValueError(f"sex must be 'male' or 'female', got {sex!r}")
    if not (np.isfinite(height) and 0.5 <= height <= 2.5):
        raise ValueError(f"height must be a stature in metres (0.5 .. 2.5), got {height!r}")
    if not (np.isfinite(mass) and 10.0 <= mass <= 300.0):
        raise ValueError(f"mass must be a body mass in kg (10 .. 300), got {mass!r}")
    table = DE_LEVA_1996[sex]
    scale = height / table["stature"]
    out = {}
    for seg in SEGMENTS:
        row = table[seg]
        m = row["mass"] / 100.0 * mass
        L = row["length"] / 1000.0 * scale
        r = np.array([row["r_sag"], row["r_trans"], row["r_long"]]) / 100.0 * L
        out[seg] = {"mass": m, "length": L, "com": row["com"] / 100.0 * L, "inertia": m * r**2}
    return out


def _axes(side: str) -> dict:
    """Joint axes in the link frames (x forward, y left, z up at q = 0) for the anatomical directions."""
    s = 1.0 if side == "right" else -1.0  # mirror: the left arm's medial direction is -y
    return {
        "shoulder_flexion": [0, -1, 0],        # -z (hanging) -> +x (forward)
        "shoulder_abduction": [-s, 0, 0],      # -z -> lateral (-y for the right arm)
        "shoulder_rotation": [0, 0, s],        # flexed forearm (+x) -> medial (+y for the right arm)
        "elbow_flexion": [0, -1, 0],           # forearm -z -> +x
        "forearm_pronation": [0, 0, s],        # palm normal (medial) -> backward
        "wrist_flexion": [s, 0, 0],            # hand -z -> towards the palm (medial)
        "wrist_deviation": [0, -1, 0],         # hand -z -> towards the thumb (+x)
    }


def human_arm(height: float = 1.75, mass: float = 75.0, side: str = "right",
              shoulder: str = "flexion_abduction_rotation", sex: str = "male", payload: float = 0.0,
              gravity=(0.0, 0.0, -9.81)) -> Model:
    """7-DOF human upper limb (Model), de Leva 1996 segments scaled to `height` [m] and `mass` [kg].

    side: "right" or "left"; shoulder: "flexion_abduction_rotation" or "abduction_flexion_rotation"
    (order of the three shoulder rotations); sex: "male" or "female" (de Leva's tables);
    payload [kg]: a point mass held at the "hand" frame (e.g. 0.5 for a cup). Joint limits: the
    ranges of motion of RANGE_OF_MOTION_DEG. Zero pose, axis directions and frames: see the module
    docstring (arm hanging along -z at q = 0, gravity -z).
    """
    if side not in ("right", "left"):
        raise ValueError(f"side must be 'right' or 'left', got {side!r}")
    orders = {"flexion_abduction_rotation": ("shoulder_flexion", "shoulder_abduction"),
              "abduction_flexion_rotation": ("shoulder_abduction", "shoulder_flexion")}
    if shoulder not in orders:
        raise ValueError(f"shoulder must be one of {', '.join(orders)}, got {shoulder!r}")
    if not (np.isfinite(payload) and payload >= 0):
        raise ValueError(f"payload must be a mass >= 0 [kg], got {payload!r}")
    seg = segment_parameters(height, mass, sex)
    axes = _axes(side)

    def down(d):  # origin d metres along -z
        T = np.eye(4)
        T[2, 3] = -d
        return T

    def limits(joint):
        lo, hi = RANGE_OF_MOTION_DEG[joint]
        return {"lower": np.radians(lo), "upper": np.radians(hi)}

    def body(name):  # the segment's inertia: CoM on -z, principal axes x (sagittal), y (transverse), z (long)
        p = seg[name]
        return {"mass": p["mass"], "com": [0, 0, -p["com"]], "inertia": np.diag(p["inertia"])}

    first, second = orders[shoulder]
    b = ModelBuilder(root="thorax")
    b.add_link("shoulder_link1", parent="thorax", joint="revolute", joint_name=first, axis=axes[first], **limits(first))
    b.add_link("shoulder_link2", parent="shoulder_link1", joint="revolute", joint_name=second, axis=axes[second],
               **limits(second))
    b.add_link("upper_arm", parent="shoulder_link2", joint="revolute", joint_name="shoulder_rotation",
               axis=axes["shoulder_rotation"], **limits("shoulder_rotation"), **body("upper_arm"))
    b.add_link("elbow_link", parent="upper_arm", joint="revolute", joint_name="elbow_flexion",
               origin=down(seg["upper_arm"]["length"]), axis=axes["elbow_flexion"], **limits("elbow_flexion"))
    b.add_link("forearm", parent="elbow_link", joint="revolute", joint_name="forearm_pronation",
               axis=axes["forearm_pronation"], **limits("forearm_pronation"), **body("forearm"))
    b.add_link("wrist_link", parent="forearm", joint="revolute", joint_name="wrist_flexion",
               origin=down(seg["forearm"]["length"]), axis=axes["wrist_flexion"], **limits("wrist_flexion"))
    b.add_link("hand_link", parent="wrist_link", joint="revolute", joint_name="wrist_deviation",
               axis=axes["wrist_deviation"], **limits("wrist_deviation"), **body("hand"))
    # named frames at the joint centres and the grip point
    b.add_link("shoulder", parent="upper_arm", joint="fixed")
    b.add_link("elbow", parent="forearm", joint="fixed")
    b.add_link("wrist", parent="hand_link", joint="fixed")
    b.add_link("hand", parent="hand_link", joint="fixed", origin=down(seg["hand"]["com"]))
    if payload > 0:
        b.add_link("payload", parent="hand", joint="fixed", mass=payload, com=[0, 0, 0], inertia=np.zeros((3, 3)))
    return b.build(floating_base=False, gravity=list(gravity))
