#!/usr/bin/env bash
# Builds one of the Pinocchio C++ timing references, benchmarks/pin_NAME_bench.cpp (NAME: batch,
# coriolis, derivatives), against the `pin` wheel of a virtual environment (header-only algorithms,
# -O3 -march=native), as ../shared/bench/build_pin_bench.sh does.
# usage: benchmarks/build_pin_reference.sh NAME VENV OUT_BINARY        (a few minutes; VENV absolute: it is the rpath)
set -e
P=$(ls -d "$2"/lib/python3*/site-packages/cmeel.prefix)
g++ -O3 -march=native -DNDEBUG -std=c++17 -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 "$(dirname "$0")/pin_$1_bench.cpp" \
  -I"$P/include" -I/usr/include/eigen3 -L"$P/lib" -lboost_serialization -Wl,-rpath,"$P/lib" -o "$3"
