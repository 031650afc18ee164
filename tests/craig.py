"""Craig's two-link planar arm (Introduction to Robotics, 3rd ed., eq. 6.58), the textbook reference
several test folders share: its parameters, the closed forms of tau, M, the frame poses and the
tip Jacobian written out from the book, and the arm as a pyoptc model built two ways (ModelBuilder,
URDF text). Point masses m1, m2 at the distal ends of links of lengths l1, l2; both joints revolute
about z; gravity g along -y in the plane of motion. The closed forms must never call pyoptc.
"""

import numpy as np

import pyoptc

L1, L2, M1, M2, G = 0.7, 0.45, 2.3, 1.1, 9.81
def craig_tau(q, v, a, l1=L1, l2=L2, m1=M1, m2=M2, g=G):
    """Craig eq. 6.58."""
    (t1, t2), (d1, d2), (dd1, dd2) = q, v, a
    c1, c2, s2, c12 = np.cos(t1), np.cos(t2), np.sin(t2), np.cos(t1 + t2)
    tau1 = (
        m2 * l2**2 * (dd1 + dd2)
        + m2 * l1 * l2 * c2 * (2 * dd1 + dd2)
        + (m1 + m2) * l1**2 * dd1
        - m2 * l1 * l2 * s2 * d2**2
        - 2 * m2 * l1 * l2 * s2 * d1 * d2
        + m2 * l2 * g * c12
        + (m1 + m2) * l1 * g * c1
    )
    tau2 = m2 * l1 * l2 * c2 * dd1 + m2 * l1 * l2 * s2 * d1**2 + m2 * l2 * g * c12 + m2 * l2**2 * (dd1 + dd2)
    return np.array([tau1, tau2])


def craig_mass_matrix(q, l1=L1, l2=L2, m1=M1, m2=M2):
    c2 = np.cos(q[1])
    m12 = m2 * l2**2 + m2 * l1 * l2 * c2
    return np.array([[m12 + m2 * l1 * l2 * c2 + (m1 + m2) * l1**2, m12], [m12, m2 * l2**2]])


def craig_poses(q, l1=L1, l2=L2):
    """World poses of link1, link2 (frames at joints 1 and 2) and of the tip (distal end of link 2)."""

    def pose(angle, x, y):
        c, s = np.cos(angle), np.sin(angle)
        return np.array([[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    t1, t12 = q[0], q[0] + q[1]
    x2, y2 = l1 * np.cos(t1), l1 * np.sin(t1)
    return {
        "link1": pose(t1, 0, 0),
        "link2": pose(t12, x2, y2),
        "tip": pose(t12, x2 + l2 * np.cos(t12), y2 + l2 * np.sin(t12)),
    }


def craig_tip_jacobian(q, l1=L1, l2=L2):
    s1, c1, s12, c12 = np.sin(q[0]), np.cos(q[0]), np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    J = np.zeros((6, 2))
    J[0] = [-l1 * s1 - l2 * s12, -l2 * s12]
    J[1] = [l1 * c1 + l2 * c12, l2 * c12]
    J[5] = [1, 1]
    return J


def translation(x, y=0.0, z=0.0):
    T = np.eye(4)
    T[:3, 3] = x, y, z
    return T


def craig_builder_model(m2=M2, tip=False):
    """The arm built with ModelBuilder (root link "base"; a massless frame "tip" at the distal end of
    link 2 with tip=True); m2 [kg] the second point mass."""
    b = pyoptc.ModelBuilder()  # root link "base"
    zero = np.zeros((3, 3))  # point masses
    b.add_link("link1", parent="base", joint="revolute", axis=[0, 0, 1], origin=np.eye(4),
               mass=M1, com=[L1, 0, 0], inertia=zero)
    b.add_link("link2", parent="link1", joint="revolute", axis=[0, 0, 1], origin=translation(L1),
               mass=m2, com=[L2, 0, 0], inertia=zero)
    if tip:
        b.add_link("tip", parent="link2", joint="fixed", origin=translation(L2))
    return b.build(floating_base=False, gravity=[0, -G, 0])


def craig_model_with_tip(m2=M2):
    return craig_builder_model(m2, tip=True)


CRAIG_URDF = f"""<?xml version="1.0"?>
<robot name="craig_two_link">
  <link name="base"/>
  <link name="link1">
    <inertial><origin xyz="{L1} 0 0" rpy="0 0 0"/><mass value="{M1}"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="{L2} 0 0" rpy="0 0 0"/><mass value="{M2}"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="{L1} 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/><child link="tip"/><origin xyz="{L2} 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"""
