// The checks every model passes (validate.hpp): a model built from a URDF passes them, and each edit
// that makes it non-physical or inconsistent (a negative mass, a stretched rotation, a tree out of
// depth-first order, a denormal moment, a limit above another...) is refused, naming the field.
#include <cmath>

#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/urdf.hpp"
#include "pyoptc/validate.hpp"

using namespace pyoptc;

namespace {

Model tree(bool floating = false) { return *model_from_urdf(test::tree_urdf, floating, Vec3(0, 0, -9.81)); }

template <class Edit>
void refused(Edit edit, const char* fragment, bool floating = false) {
  Model m = tree(floating);
  edit(m);
  CHECK_THROWS_WITH_AS(validate_model(m), doctest::Contains(fragment), ModelError);
}

}  // namespace

TEST_CASE("a model from a URDF passes, fixed or floating") {
  for (const bool floating : {false, true}) {
    const Model m = tree(floating);
    std::vector<std::string> notes;
    CHECK_NOTHROW(validate_model(m, &notes));
    CHECK(notes.empty());
  }
}

TEST_CASE("non-physical numbers are refused, naming the body") {
  refused([](Model& m) { m.I[2].m = -50.0; }, "I of body 2 ('l3'): negative mass");
  refused([](Model& m) { m.I[1].m = 1e-300, m.I[1].h *= 1e-300, m.I[1].Io *= 1e-300; }, "below 1e-50");
  refused([](Model& m) { m.I[1].Io(0, 0) = 1e-320; }, "moment of inertia");
  refused([](Model& m) { m.I[2].Io(0, 0) = -1.0; }, "not positive semi-definite");
  refused([](Model& m) { m.I[0].h = Vec3(1, 0, 0), m.I[0].m = 0.0; }, "without mass");
  refused([](Model& m) { m.Xtree[1].E(0, 0) = 2.0; }, "Xtree of body 1 ('l2') rotation is not orthonormal");
  refused([](Model& m) { m.Xtree[1].r[0] = 1e60; }, "Xtree of body 1 ('l2') [1e+60, 0, 0] is beyond");
  refused([](Model& m) { m.frames[2].X.E(1, 1) = 0.5; }, "rotation is not orthonormal");
  refused([](Model& m) { m.frames[1].link_mass = -1.0; }, "link_mass");
  refused([](Model& m) { m.gravity[2] = 1e60; }, "gravity");
  refused([](Model& m) { m.lower_position_limit[0] = 4.0; }, "position limits [0]");
  refused([](Model& m) { m.effort_limit[1] = -1.0; }, "effort_limit[1]");
  refused([](Model& m) { m.armature[0] = std::nan(""); }, "armature[0]");
  refused([](Model& m) { m.damping[0] = 1.0; }, "damping[0] of the floating base", true);
  refused([](Model& m) { m.actuated[0] = true; }, "the floating base has no motor", true);
  refused([](Model& m) { m.root_inertia.m = 1.0; }, "root_inertia of a floating base", true);
}

TEST_CASE("an inconsistent tree is refused: order, indices, axes, sizes, names") {
  refused([](Model& m) { m.parent[1] = 1; }, "parent of body 1");
  // bodies l1, l2, l3, branch with parents -1, 0, 1, 0; l3 under l1 and branch under l2 leaves l2's
  // subtree {1, 3} non-contiguous (parents before children, but not depth-first)
  refused([](Model& m) { m.parent = {-1, 0, 0, 1}; }, "depth-first");
  refused([](Model& m) { m.idx_v[2] = 0; }, "idx_q / idx_v / nv_joint of body 2");
  refused([](Model& m) { m.axis[0] = Vec3(0, 0, 2); }, "axis / S of body 0");
  refused([](Model& m) { m.axis_index[0] = 1; }, "axis_index of body 0");
  refused([](Model& m) { m.subtree_nv[0] = 1; }, "subtree_nv");
  refused([](Model& m) { m.S.pop_back(); }, "S has 3 entries, expected 4");
  refused([](Model& m) { m.joint_name[2] = m.joint_name[1]; }, "joint_name of body 2");
  refused([](Model& m) { m.frames[1].body = 9; }, "does not exist");
  refused([](Model& m) { m.joint_type[1] = JointType::free_flyer; }, "free_flyer joint of body 1");
}

TEST_CASE("a triangle-inequality defect is a note, not an error") {
  Model m = tree();
  m.I[0] = Inertia::from_com(1.0, Vec3::Zero(), Vec3(0.01, 0.01, 0.05).asDiagonal());
  std::vector<std::string> notes;
  CHECK_NOTHROW(validate_model(m, &notes));
  REQUIRE(notes.size() == 1);
  CHECK(notes[0].find("I of body 0") != std::string::npos);
}
