cmake_minimum_required(VERSION 3.18)
project(pyoptc LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Built from source on the machine that runs it; turn off to make a portable wheel.
option(PYOPTC_NATIVE "Optimize for this machine's CPU (-march=native)" ON)
option(PYOPTC_PYTHON "Build the Python extension pyoptc._core" ON)
option(PYOPTC_BUILD_TESTS "Build the C++ test executable (doctest) and register it with CTest" OFF)
# Checked build for the test suite, e.g. -DPYOPTC_SANITIZE=address,undefined (or thread); README, "Sanitizers".
set(PYOPTC_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list; empty: none")
if(PYOPTC_SANITIZE)
  add_compile_options(-fsanitize=${PYOPTC_SANITIZE} -fno-omit-frame-pointer -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=${PYOPTC_SANITIZE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)

# The C++ core (no Python): models, spatial algebra, algorithms.
add_library(pyoptc_core STATIC
  cpp/src/model.cpp cpp/src/builder.cpp cpp/src/urdf.cpp cpp/src/kinematics.cpp
  cpp/src/rnea.cpp cpp/src/aba.cpp cpp/src/crba.cpp cpp/src/energy.cpp
  cpp/src/integrate.cpp cpp/src/control.cpp cpp/src/simulate.cpp
  cpp/src/coriolis.cpp cpp/src/operational_space.cpp cpp/src/derivatives.cpp cpp/src/centroidal.cpp cpp/src/mimic.cpp)
target_include_directories(pyoptc_core PUBLIC cpp/include)
target_include_directories(pyoptc_core PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(pyoptc_core PUBLIC Eigen3::Eigen PRIVATE ${urdfdom_LIBRARIES})
target_compile_options(pyoptc_core PUBLIC $<$<CONFIG:Release>:-O3> -Wall -Wextra)
target_compile_definitions(pyoptc_core PUBLIC $<$<CONFIG:Release>:NDEBUG>)
if(PYOPTC_NATIVE)
  target_compile_options(pyoptc_core PUBLIC -march=native)
endif()

if(PYOPTC_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core
    cpp/bindings/module.cpp cpp/bindings/arrays.cpp
    cpp/bindings/expose_model.cpp cpp/bindings/expose_algorithms.cpp cpp/bindings/expose_simulation.cpp
    cpp/bindings/expose_pickle.cpp cpp/bindings/expose_analysis.cpp cpp/bindings/expose_derivatives.cpp
    cpp/bindings/expose_motion.cpp)
  target_link_libraries(_core PRIVATE pyoptc_core)
  install(TARGETS _core LIBRARY DESTINATION pyoptc)
  # The instruction-set extensions the build may use (the compiler's predefined __AVX2__, ...), next
  # to _core: pyoptc/_cpu.py checks them against the running CPU before loading _core, so that a build
  # moved to an older CPU fails with an ImportError naming them instead of an illegal instruction.
  set(_isa_flags ${CMAKE_CXX_FLAGS})
  if(PYOPTC_NATIVE)
    list(APPEND _isa_flags -march=native)
  endif()
  separate_arguments(_isa_flags)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} ${_isa_flags} -dM -E -x c++ /dev/null
                  OUTPUT_VARIABLE _defines ERROR_QUIET)
  string(REGEX MATCHALL "__(AVX[A-Z0-9]*|FMA|BMI2?|F16C|SSE4_[12]|SSSE3|POPCNT|LZCNT|MOVBE|ADX)__ " _isa "${_defines}")
  string(REPLACE "__" "" _isa "${_isa}")
  string(REPLACE " " "" _isa "${_isa}")
  list(SORT _isa)
  string(REPLACE ";" "\n" _isa "${_isa}")
  file(WRITE ${CMAKE_BINARY_DIR}/_core.isa "${_isa}\n")
  install(FILES ${CMAKE_BINARY_DIR}/_core.isa DESTINATION pyoptc)
endif()

# The C++ library tested as C++ (no Python): tests/cpp, run by `ctest` (see run.sh).
if(PYOPTC_BUILD_TESTS)
  find_package(doctest REQUIRED)
  enable_testing()
  # One file per header of cpp/include/pyoptc (as Pinocchio's unittest/), one executable.
  add_executable(pyoptc_core_tests tests/cpp/main.cpp
    tests/cpp/test_aba.cpp tests/cpp/test_builder.cpp tests/cpp/test_control.cpp tests/cpp/test_coriolis.cpp
    tests/cpp/test_cos_sin.cpp tests/cpp/test_crba.cpp tests/cpp/test_data.cpp tests/cpp/test_derivatives.cpp
    tests/cpp/test_energy.cpp tests/cpp/test_errors.cpp tests/cpp/test_friction.cpp tests/cpp/test_integrate.cpp
    tests/cpp/test_joint.cpp tests/cpp/test_kinematics.cpp tests/cpp/test_model.cpp
    tests/cpp/test_operational_space.cpp tests/cpp/test_outputs.cpp tests/cpp/test_rnea.cpp
    tests/cpp/test_simulate.cpp tests/cpp/test_spatial.cpp tests/cpp/test_urdf.cpp tests/cpp/test_centroidal.cpp
    tests/cpp/test_mimic.cpp)
  target_link_libraries(pyoptc_core_tests PRIVATE pyoptc_core doctest::doctest)
  # Compiled in two batches of files (a unity build): Eigen's headers and templates are then compiled
  # twice, not once per file (2.3x less compiler time). So helpers of different test files must not
  # share a name; main.cpp (doctest's main) stays apart.
  set_target_properties(pyoptc_core_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 11)
  set_source_files_properties(tests/cpp/main.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  target_compile_definitions(pyoptc_core_tests PRIVATE PYOPTC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/tests/data")
  add_test(NAME pyoptc_core_tests COMMAND pyoptc_core_tests)
endif()
