"""The shipped 7-DOF human arm (pyoptc.models.human_arm).

Expected values are de Leva 1996 Table 4 and the AAOS ranges of motion, written out here.
"""

import numpy as np
import pytest

import pyoptc
from pyoptc.models import human_arm
from oracles import assert_close

# de Leva 1996 Table 4 (males): mass %, length mm (reference stature 1741 mm)
UPPER_ARM, FOREARM, HAND = (2.71, 281.7, 57.72), (1.62, 268.9, 45.74), (0.61, 86.2, 79.00)
JOINTS = ["shoulder_flexion", "shoulder_abduction", "shoulder_rotation", "elbow_flexion",
          "forearm_pronation", "wrist_flexion", "wrist_deviation"]


def test_structure():
    model = human_arm()
    assert model.nq == model.nv == 7
    assert list(model.joint_names) == JOINTS
    for frame in ("thorax", "shoulder", "elbow", "wrist", "hand"):
        assert frame in model.frame_names
    assert_close(model.gravity, [0, 0, -9.81], 0.0, "gravity")


@pytest.mark.parametrize("sex,fraction", [("male", 2.71 + 1.62 + 0.61), ("female", 2.55 + 1.38 + 0.56)])
def test_mass_is_the_upper_limb_fraction(sex, fraction):
    for mass in (55.0, 75.0, 102.0):
        assert human_arm(mass=mass, sex=sex).total_mass == pytest.approx(fraction / 100 * mass, rel=1e-12)
    model = human_arm(mass=80.0)
    assert model.frame_mass("upper_arm") == pytest.approx(0.0271 * 80.0, rel=1e-12)
    assert model.frame_mass("forearm") == pytest.approx(0.0162 * 80.0, rel=1e-12)
    assert model.frame_mass("hand_link") == pytest.approx(0.0061 * 80.0, rel=1e-12)
    assert human_arm(mass=80.0, payload=0.5).total_mass == pytest.approx(0.0494 * 80.0 + 0.5, rel=1e-12)


def test_zero_pose_lengths_scale_with_height():
    for h in (1.55, 1.75, 1.95):
        model = human_arm(height=h)
        s = h / 1.741
        q0 = np.zeros(7)
        assert_close(pyoptc.frame_pose(model, q0, "shoulder")[:3, 3], [0, 0, 0], 1e-15, "shoulder")
        assert_close(pyoptc.frame_pose(model, q0, "elbow")[:3, 3], [0, 0, -0.2817 * s], 1e-12, "elbow")
        assert_close(pyoptc.frame_pose(model, q0, "wrist")[:3, 3], [0, 0, -(0.2817 + 0.2689) * s], 1e-12, "wrist")
        assert_close(pyoptc.frame_pose(model, q0, "hand")[:3, 3], [0, 0, -(0.2817 + 0.2689 + 0.79 * 0.0862) * s],
                     1e-12, "hand at the hand CoM")
        com = (0.0271 * 0.5772 * 0.2817 + 0.0162 * (0.2817 + 0.4574 * 0.2689)
               + 0.0061 * (0.2817 + 0.2689 + 0.79 * 0.0862)) / 0.0494 * s
        assert_close(pyoptc.center_of_mass(model, q0), [0, 0, -com], 1e-12, "CoM")
        assert_close(pyoptc.gravity(model, q0), np.zeros(7), 1e-12, "hanging arm: no gravity torque")


def test_inertia_scales_with_mass_times_height_squared(rng):
    a, b = human_arm(height=1.6, mass=60.0), human_arm(height=1.9, mass=90.0)
    for _ in range(3):
        q = pyoptc.random_configuration(a, rng)
        assert_close(pyoptc.crba(b, q), pyoptc.crba(a, q) * (90 / 60) * (1.9 / 1.6) ** 2, 1e-12, "M scaling")
        assert_close(pyoptc.gravity(b, q), pyoptc.gravity(a, q) * (90 / 60) * (1.9 / 1.6), 1e-12, "g scaling")


def test_joint_ranges_aaos():
    deg = {"shoulder_flexion": (-60, 180), "shoulder_abduction": (-45, 180), "shoulder_rotation": (-90, 70),
           "elbow_flexion": (0, 150), "forearm_pronation": (-80, 80), "wrist_flexion": (-70, 80),
           "wrist_deviation": (-30, 20)}
    model = human_arm()
    lo, hi = np.degrees(model.lower_position_limit), np.degrees(model.upper_position_limit)
    for k, name in enumerate(model.joint_names):
        assert (lo[k], hi[k]) == pytest.approx(deg[name], abs=1e-9), name


@pytest.mark.parametrize("shoulder", ["flexion_abduction_rotation", "abduction_flexion_rotation"])
@pytest.mark.parametrize("side", ["right", "left"])
def test_anatomical_directions(side, shoulder):
    model = human_arm(side=side, shoulder=shoulder)
    lateral = -1.0 if side == "right" else 1.0  # world y of the arm's lateral side
    L = -pyoptc.frame_pose(model, np.zeros(7), "hand")[2, 3]

    def hand(**angles):
        q = np.array([np.radians(angles.get(j, 0.0)) for j in model.joint_names])
        return pyoptc.frame_pose(model, q, "hand")[:3, 3]

    assert_close(hand(shoulder_flexion=90), [L, 0, 0], 1e-12, "flexion: forward")
    assert_close(hand(shoulder_abduction=90), [0, lateral * L, 0], 1e-12, "abduction: sideways")
    fore = hand(elbow_flexion=90)
    assert fore[0] > 0.25 and abs(fore[1]) < 1e-12, "elbow flexion: forearm forward"
    medial = hand(elbow_flexion=90, shoulder_rotation=45)
    assert medial[1] * lateral < -0.1, "internal rotation: forearm towards the body"
    wrist = pyoptc.frame_pose(model, np.zeros(7), "wrist")[:3, 3]
    flexed = hand(wrist_flexion=90) - wrist
    assert flexed[1] * lateral < -0.05, "wrist flexion: towards the palm (medial at mid-position)"
    radial = hand(wrist_deviation=20) - wrist
    assert radial[0] > 0.01, "radial deviation: towards the thumb (forward)"
    pron = pyoptc.frame_pose(model, np.radians([0, 0, 0, 0, 90, 0, 0]), "hand")[:3, :3]  # (joint 4 in both orders)
    # the palm normal (medial at mid-position) turns backwards in pronation
    assert_close(pron @ np.array([0, -lateral, 0]), [-1, 0, 0], 1e-12, "pronation")


def test_bad_arguments():
    for kwargs in ({"side": "middle"}, {"height": -1.0}, {"mass": float("nan")}, {"sex": "x"},
                   {"shoulder": "zyx"}, {"payload": -0.1}):
        with pytest.raises(ValueError):
            human_arm(**kwargs)
