cmake_minimum_required(VERSION 3.18)
project(pyoptc LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# The instruction sets the core is compiled for. Native (the default of builds from source, run.sh):
# one build for this machine's CPU (-march=native). Portable (OFF; the wheel, see pyproject.toml): one
# build per level of PYOPTC_ISA_LEVELS, each a complete pyoptc._core, of which pyoptc/_cpu.py loads the
# best one the running CPU supports (docs/release.md).
option(PYOPTC_NATIVE "Optimize for this machine's CPU (-march=native)" ON)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(_default_levels "x86-64-v2;x86-64-v3")
else()
  set(_default_levels "baseline")  # (aarch64, ...: the compiler's default target)
endif()
set(PYOPTC_ISA_LEVELS "${_default_levels}" CACHE STRING
    "Portable build: the -march= levels to build (x86-64-v2;x86-64-v3;x86-64-v4), or baseline (no -march)")
option(PYOPTC_PYTHON "Build the Python extension pyoptc._core" ON)
option(PYOPTC_BUILD_TESTS "Build the C++ test executable (doctest) and register it with CTest" OFF)
# Checked build for the test suite, e.g. -DPYOPTC_SANITIZE=address,undefined (or thread); docs/development.md, "Sanitizers".
set(PYOPTC_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list; empty: none")
if(PYOPTC_SANITIZE)
  add_compile_options(-fsanitize=${PYOPTC_SANITIZE} -fno-omit-frame-pointer -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=${PYOPTC_SANITIZE})
endif()

if(PYOPTC_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
endif()

# Eigen (headers) and urdfdom (+ urdfdom_headers, console_bridge, tinyxml(2)): the system's (Debian:
# libeigen3-dev liburdfdom-dev), else the pip packages of the Python environment: cmeel-eigen,
# cmeel-urdfdom, ... (pyproject.toml's build requirements, so an isolated `pip install` or
# `python -m build` needs no system package), which install under <site-packages>/cmeel.prefix.
find_package(Eigen3 3.3 QUIET NO_MODULE)
find_package(urdfdom QUIET)
set(PYOPTC_URDFDOM_FROM_PIP OFF)
if(NOT (Eigen3_FOUND AND urdfdom_FOUND) AND Python_EXECUTABLE)
  execute_process(COMMAND ${Python_EXECUTABLE} -c
    "import pathlib, sys; print(';'.join(str(p) for p in (pathlib.Path(s, 'cmeel.prefix') for s in sys.path) if p.is_dir()))"
    OUTPUT_VARIABLE _cmeel_prefixes OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND CMAKE_PREFIX_PATH ${_cmeel_prefixes})
  find_package(Eigen3 3.3 QUIET NO_MODULE)
  if(NOT urdfdom_FOUND)
    find_package(urdfdom QUIET)
    set(PYOPTC_URDFDOM_FROM_PIP ${urdfdom_FOUND})
  endif()
endif()
set(_install_hint "install it from your system's packages, or `pip install` the name in brackets into the \
Python environment of the build (pip's isolated builds of pyoptc get these from pyproject.toml), or pass \
-DCMAKE_PREFIX_PATH=<its install prefix>")
if(NOT Eigen3_FOUND)
  message(FATAL_ERROR "Eigen 3.3 or later not found (Debian: libeigen3-dev) [cmeel-eigen]: ${_install_hint}")
endif()
if(NOT urdfdom_FOUND)
  message(FATAL_ERROR "urdfdom not found (Debian: liburdfdom-dev, with urdfdom_headers, console_bridge and \
tinyxml) [cmeel-urdfdom cmeel-urdfdom-headers]: ${_install_hint}")
endif()
# urdf.cpp captures urdfdom's messages with console_bridge's output handler: its headers and library
# directly (the system's are on the compiler's default paths; pip's cmeel-console-bridge is not).
find_package(console_bridge QUIET)
if(NOT console_bridge_FOUND)
  message(FATAL_ERROR "console_bridge not found (Debian: libconsole-bridge-dev) [cmeel-console-bridge]: ${_install_hint}")
endif()
message(STATUS "pyoptc: Eigen ${Eigen3_VERSION} (${Eigen3_DIR}), urdfdom ${urdfdom_VERSION} (${urdfdom_DIR}), \
console_bridge (${console_bridge_DIR})")

# The C++ core (no Python): models, spatial algebra, algorithms: every .cpp of cpp/src (one per
# algorithm), and the bindings every .cpp of cpp/bindings; each instruction set compiles the same files.
file(GLOB PYOPTC_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
file(GLOB PYOPTC_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings/*.cpp)

# One build of the core for the instruction set of the compiler flags ARGN (empty: the compiler's default).
function(pyoptc_add_core target)
  add_library(${target} STATIC ${PYOPTC_CORE_SOURCES})
  target_include_directories(${target} PUBLIC cpp/include)
  target_include_directories(${target} PRIVATE ${urdfdom_INCLUDE_DIRS} ${console_bridge_INCLUDE_DIRS})
  target_link_libraries(${target} PUBLIC Eigen3::Eigen PRIVATE ${urdfdom_LIBRARIES} ${console_bridge_LIBRARIES})
  target_compile_options(${target} PUBLIC $<$<CONFIG:Release>:-O3> -Wall -Wextra ${ARGN})
  target_compile_definitions(${target} PUBLIC $<$<CONFIG:Release>:NDEBUG>)
endfunction()

# The extension pyoptc._core on the core of target `core`, installed into `destination` beside the
# instruction-set extensions it may use (the compiler's predefined __AVX2__, ... for its flags ARGN):
# pyoptc/_cpu.py compares them with the running CPU before it loads the extension, so that a build
# moved to an older CPU fails with an ImportError naming them instead of an illegal instruction.
function(pyoptc_add_extension name core destination)
  pybind11_add_module(_core_${name} ${PYOPTC_BINDING_SOURCES})
  target_link_libraries(_core_${name} PRIVATE ${core})
  set(_out ${CMAKE_BINARY_DIR}/isa/${name})
  set_target_properties(_core_${name} PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${_out})
  if(PYOPTC_URDFDOM_FROM_PIP)  # (pip's urdfdom & co. go into the package, pyoptc/_libs, found by the RPATH)
    set_target_properties(_core_${name} PROPERTIES INSTALL_RPATH "$ORIGIN/../../_libs")
    install(TARGETS _core_${name} RUNTIME_DEPENDENCY_SET pyoptc_pip_libraries LIBRARY DESTINATION ${destination})
  else()
    install(TARGETS _core_${name} LIBRARY DESTINATION ${destination})
  endif()
  set(_flags ${CMAKE_CXX_FLAGS} ${ARGN})
  separate_arguments(_flags)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} ${_flags} -dM -E -x c++ /dev/null
                  OUTPUT_VARIABLE _defines ERROR_QUIET)
  string(REGEX MATCHALL "__(AVX[A-Z0-9]*|FMA|BMI2?|F16C|SSE3|SSE4_[12]|SSSE3|POPCNT|LZCNT|MOVBE|ADX|LAHF_SAHF)__ " _isa "${_defines}")
  string(REPLACE "__" "" _isa "${_isa}")
  string(REPLACE " " "" _isa "${_isa}")
  list(SORT _isa)
  string(REPLACE ";" "\n" _isa "${_isa}")
  file(WRITE ${_out}/_core.isa "${_isa}\n")
  install(FILES ${_out}/_core.isa DESTINATION ${destination})
endfunction()

# Each build: (name, flags); installed as pyoptc/_isa/<name>/_core (pyoptc/_cpu.py lists that folder).
if(PYOPTC_NATIVE)
  set(_names native)
  set(_flags_native -march=native)
else()
  set(_names "")
  foreach(level IN LISTS PYOPTC_ISA_LEVELS)
    string(MAKE_C_IDENTIFIER "${level}" name)  # x86-64-v3 -> x86_64_v3
    list(APPEND _names ${name})
    if(level STREQUAL "baseline")
      set(_flags_${name} "")
    else()
      set(_flags_${name} -march=${level})
    endif()
  endforeach()
endif()
foreach(name IN LISTS _names)
  pyoptc_add_core(pyoptc_core_${name} ${_flags_${name}})
  if(PYOPTC_PYTHON)
    pyoptc_add_extension(${name} pyoptc_core_${name} pyoptc/_isa/${name} ${_flags_${name}})
  endif()
endforeach()
if(PYOPTC_PYTHON AND PYOPTC_URDFDOM_FROM_PIP)
  if(CMAKE_VERSION VERSION_LESS 3.21)
    message(FATAL_ERROR "urdfdom from pip (cmeel-urdfdom) is bundled into the package by CMake 3.21 or later")
  endif()
  install(RUNTIME_DEPENDENCY_SET pyoptc_pip_libraries POST_INCLUDE_REGEXES "cmeel\\.prefix" POST_EXCLUDE_REGEXES ".*"
          LIBRARY DESTINATION pyoptc/_libs)
endif()
# The C++ tests' core: the native one, or the portable build's first (lowest) level.
list(GET _names 0 _first)
add_library(pyoptc_core ALIAS pyoptc_core_${_first})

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
    tests/cpp/test_mimic.cpp tests/cpp/test_tree_factorization.cpp tests/cpp/test_proximal.cpp
    tests/cpp/test_contact_dynamics.cpp tests/cpp/test_contact_derivatives.cpp tests/cpp/test_cone_solver.cpp
    tests/cpp/test_contact_simulation.cpp tests/cpp/test_validate.cpp tests/cpp/test_ocp_qp.cpp
    tests/cpp/test_shooting_step.cpp tests/cpp/test_parallel.cpp)
  target_link_libraries(pyoptc_core_tests PRIVATE pyoptc_core doctest::doctest)
  # Compiled in two batches of files (a unity build): Eigen's headers and templates are then compiled
  # twice, not once per file (2.3x less compiler time). So helpers of different test files must not
  # share a name; main.cpp (doctest's main) stays apart.
  set_target_properties(pyoptc_core_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 11)
  set_source_files_properties(tests/cpp/main.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  target_compile_definitions(pyoptc_core_tests PRIVATE PYOPTC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/tests/data")
  add_test(NAME pyoptc_core_tests COMMAND pyoptc_core_tests)
endif()
