// The per-call workspace (data.hpp): sized for a model and re-sized for another, and the per-thread
// pool that lends one per call (nested calls get their own, a returned one is lent again).
#include <thread>

#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/coriolis.hpp"
#include "pyoptc/data.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;

TEST_CASE("Data fits the model it is sized for, and another after resize") {
  const auto tree = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  const test::CraigArm arm;
  const auto small = arm.model();
  Data data(*tree);
  CHECK(data.fits(*tree));
  CHECK(!data.fits(*small));
  CHECK(data.zero.size() == tree->nv);
  CHECK(data.zero.norm() == 0.0);
  data.resize(*small);
  CHECK(data.fits(*small));
  CHECK(!data.fits(*tree));
  CHECK(fits(*small, data, {{2, small->nv}}));
  CHECK(!fits(*small, data, {{3, small->nv}}));  // an argument of the wrong size
}

TEST_CASE("Lent: nested loans are distinct, a returned workspace is lent again, each thread has its own pool") {
  const auto tree = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  const Data* first = nullptr;
  {
    Workspace outer(*tree);
    first = &*outer;
    Workspace inner(*tree);  // (a call made from inside another)
    CHECK(&*inner != &*outer);
    CHECK(inner->fits(*tree));
  }
  {
    Workspace again(*tree);
    CHECK(&*again == first);  // the last one returned is lent first
  }
  const Data* other_thread = nullptr;
  std::thread([&] {
    Workspace there(*tree);
    other_thread = &*there;
  }).join();
  CHECK(other_thread != first);
  Lent<CoriolisData> cd(*tree);  // any workspace type with T(model) and resize(model)
  CHECK(cd->s.size() == size_t(tree->nv));
}
