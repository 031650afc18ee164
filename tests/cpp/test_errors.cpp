// The two kinds of error (errors.hpp) and where each comes from: bad arguments are InvalidArgument
// (Python's ValueError), a model no robot can have is ModelError (pyoptc.URDFError); they must not
// be confused, since Python maps them to different exception types.
#include <type_traits>

#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/aba.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;

TEST_CASE("InvalidArgument is a std::invalid_argument, ModelError a std::runtime_error, and neither is the other") {
  CHECK(std::is_base_of_v<std::invalid_argument, InvalidArgument>);
  CHECK(std::is_base_of_v<std::runtime_error, ModelError>);
  CHECK(!std::is_base_of_v<std::runtime_error, InvalidArgument>);
  CHECK(!std::is_base_of_v<std::logic_error, ModelError>);
  const auto model = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  CHECK_THROWS_AS(model->frame_id("nope"), InvalidArgument);                                  // an argument
  CHECK_THROWS_AS(model_from_urdf("<robot name='r'/>", false, Vec3(0, 0, -9.81)), ModelError);  // a file
  try {
    model->frame_id("nope");
  } catch (const std::exception& e) {
    CHECK(std::string(e.what()).find("nope") != std::string::npos);
  }
}
