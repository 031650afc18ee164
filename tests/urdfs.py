"""URDF text the tests write: pieces of a robot (``inertial``, ``link``, ``joint``, ``robot``), a valid
2-joint chain that the bad-input cases alter one thing of (``good_parts``, ``GOOD_XML``), long
chains and wide stars for the size tests (``chain_urdf``, ``chain_xml``, ``star_urdf``), two sliders of which one
mimics the other (``MIMIC_SLIDERS``, for the refusals of contacts on mimic models). Text only:
it must not load a model (it does not import pyoptc).
"""
import math


def inertial(mass=1.0, ixx=0.01, iyy=0.01, izz=0.01, ixy=0.0, ixz=0.0, iyz=0.0,
             xyz="0 0 0", rpy="0 0 0"):
    return (f'<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>'
            f'</inertial>')


def link(name, massless=False, **kw):
    if massless:
        return f'<link name="{name}"/>'
    return f'<link name="{name}">{inertial(**kw)}</link>'


def joint(name, parent, child, jtype="revolute", axis="0 0 1", xyz="0 0 0.1",
          rpy="0 0 0", lower=-1.0, upper=1.0, extra=""):
    lim = ""
    if jtype in ("revolute", "prismatic"):
        lim = f'<limit lower="{lower}" upper="{upper}" effort="10" velocity="2"/>'
    ax = f'<axis xyz="{axis}"/>' if axis is not None and jtype != "fixed" else ""
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/>{ax}{lim}{extra}</joint>')


def robot(*parts, name="bad_robot"):
    return '<?xml version="1.0"?>\n<robot name="%s">\n%s\n</robot>\n' % (name, "\n".join(parts))


def good_parts():
    """A valid 2-joint chain; bad cases alter one thing of it."""
    return [
        link("base"),
        link("upper_arm", xyz="0.1 0 0"),
        joint("shoulder_joint", "base", "upper_arm"),
        link("fore_arm", xyz="0.1 0 0"),
        joint("elbow_joint", "upper_arm", "fore_arm", axis="0 1 0", xyz="0.2 0 0"),
    ]


GOOD_XML = robot(*good_parts())


AXES = ("0 0 1", "0 1 0", "1 0 0")


def chain_urdf(n, length=0.02, mass=0.1, inertia=1e-3, jtype="revolute"):
    """Serial chain base -> l1 -> ... -> ln, axes cycling z, y, x; isotropic link inertia
    (keeps the mass matrix reasonably conditioned even for thousands of links)."""
    parts = ['<?xml version="1.0"?>', f'<robot name="chain{n}">',
             '<link name="l0"><inertial><mass value="1"/>'
             '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>']
    for i in range(1, n + 1):
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="0 0 {length / 2}"/><mass value="{mass}"/>'
            f'<inertia ixx="{inertia}" iyy="{inertia}" izz="{inertia}" ixy="0" ixz="0" iyz="0"/>'
            f'</inertial></link>')
        parts.append(
            f'<joint name="j{i}" type="{jtype}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="0 0 {length if i > 1 else 0.0}"/><axis xyz="{AXES[i % 3]}"/>'
            f'<limit lower="-3" upper="3" effort="100" velocity="10"/></joint>')
    parts.append('</robot>')
    return "\n".join(parts)


def star_urdf(n):
    """n single-link branches hanging off one root."""
    parts = ['<?xml version="1.0"?>', '<robot name="star">',
             '<link name="hub"><inertial><mass value="1"/>'
             '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>']
    for i in range(n):
        ang = 2 * math.pi * i / n
        parts.append(
            f'<link name="b{i}"><inertial><origin xyz="0.1 0 0"/><mass value="0.2"/>'
            f'<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>')
        parts.append(
            f'<joint name="s{i}" type="revolute"><parent link="hub"/><child link="b{i}"/>'
            f'<origin xyz="{0.3 * math.cos(ang)} {0.3 * math.sin(ang)} 0" rpy="0 0 {ang}"/>'
            f'<axis xyz="{AXES[i % 3]}"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>')
    parts.append('</robot>')
    return "\n".join(parts)


def link_xml(name, mass=1.0, inertia=(1, 1, 1, 0, 0, 0), com=(0, 0, 0)):
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return (f'<link name="{name}"><inertial><origin xyz="{com[0]} {com[1]} {com[2]}"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="{ixy}" ixz="{ixz}" iyz="{iyz}"/></inertial></link>')


def chain_xml(n, geometry=False):
    s = ['<robot name="chain"><link name="base"/>']
    shape = ('<visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.02" length="0.1"/></geometry>'
             '<material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>'
             '<collision><geometry><mesh filename="package://chain/link.stl" scale="1 1 1"/></geometry></collision>')
    for i in range(1, n + 1):
        link = link_xml(f"l{i}", 1.0, (0.01, 0.01, 0.01, 0, 0, 0), (0, 0, 0.05))
        if geometry:
            link = link.replace("</link>", shape + "</link>")
        s.append(link + f'<joint name="j{i}" type="continuous"><parent link="{"base" if i == 1 else f"l{i-1}"}"/>'
                        f'<child link="l{i}"/><origin xyz="0 0 0.1"/><axis xyz="{i % 2} {1 - i % 2} 0"/></joint>')
    return "".join(s) + "</robot>"


# Links a and b on prismatic joints ja and jb, jb a <mimic> of ja (loaded with mimic=True: one coordinate).
MIMIC_SLIDERS = """<robot name="gripper"><link name="base"><inertial><mass value="1"/>
      <inertia ixx="1e-2" iyy="1e-2" izz="1e-2" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="a"><inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/>
      </inertial></link><link name="b"><inertial><mass value="0.1"/>
      <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="ja" type="prismatic"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
      <joint name="jb" type="prismatic"><parent link="base"/><child link="b"/><axis xyz="0 0 1"/><origin xyz="0.1 0 0"/>
        <limit lower="-1" upper="1" effort="10" velocity="1"/><mimic joint="ja" multiplier="1" offset="0"/></joint>
    </robot>"""
