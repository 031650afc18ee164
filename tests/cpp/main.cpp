// The C++ library tested as C++ (doctest): `ctest` in the build folder, or run.sh test.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>
