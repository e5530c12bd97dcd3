#!/usr/bin/env bash
# Build and run the C++ per-cycle benchmark (issue 5). Needs the build requirements in
# the active Python environment (pip install nanobind scikit-build-core "libpinocchio==4.1.0"
# cmeel-eigen cmeel-urdfdom-headers cmake ninja).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build/bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DMULTICONTACT_CPP_TESTS=ON \
      -DPython_EXECUTABLE="$(command -v python)" >/dev/null
cmake --build build/bench --target bench_cycle
exec build/bench/bench_cycle "$@"
