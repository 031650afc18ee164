#!/usr/bin/env bash
# Builds benchmarks/pin_derivatives_bench.cpp against the `pin` wheel of a virtual environment
# (header-only algorithms, -O3 -march=native), as ../shared/bench/build_pin_bench.sh does.
# usage: benchmarks/build_pin_derivatives_bench.sh VENV OUT_BINARY        (a few minutes)
set -e
P=$(ls -d "$1"/lib/python3*/site-packages/cmeel.prefix)
g++ -O3 -march=native -DNDEBUG -std=c++17 -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 "$(dirname "$0")/pin_derivatives_bench.cpp" \
  -I"$P/include" -I/usr/include/eigen3 -L"$P/lib" -lboost_serialization -Wl,-rpath,"$P/lib" -o "$2"
