"""pyoptc.geometry: the solids of robots and their worlds. Shapes with placements (shapes), a
robot's collision and visual geometry from its URDF with package:// resolution (urdf), exact signed
distances through coal between links and obstacles and between links (distance). This package
describes geometry and measures it at given configurations; it must not import the OCP, the
simulator or the viewer (they import it).
"""
from .distance import CollisionChecker, Distance, adjacent_or_same_body
from .shapes import Box, Capsule, Cylinder, HalfSpace, Mesh, Shape, Sphere, shape_from_dict
from .urdf import GeometryObject, RobotGeometry, load_geometry, read_urdf_text, resolve_mesh_path, srdf_disabled_pairs

__all__ = ["Box", "Capsule", "CollisionChecker", "Cylinder", "Distance", "GeometryObject", "HalfSpace", "Mesh",
           "RobotGeometry", "Shape", "Sphere", "adjacent_or_same_body", "load_geometry", "read_urdf_text",
           "resolve_mesh_path", "shape_from_dict", "srdf_disabled_pairs"]
