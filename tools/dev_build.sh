#!/usr/bin/env bash
# Developer loop: incremental CMake build of the extension into build/dev, copied next to
# the Python sources so that `PYTHONPATH=python pytest` uses it. Serialised with flock so
# that several shells can call it at once. Needs the build requirements in the active venv:
#   pip install nanobind scikit-build-core "libpinocchio==4.1.0" cmeel-eigen cmeel-urdfdom-headers "mujoco-core==4.0.1" ninja cmake
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build
exec 9>build/.dev.lock
flock 9
PY=$(command -v python)
if [ ! -f build/dev/build.ninja ]; then
  cmake -S . -B build/dev -G Ninja -DCMAKE_BUILD_TYPE=Release -DMULTICONTACT_PYTHON=ON \
        -DMULTICONTACT_CPP_TESTS=ON -DPython_EXECUTABLE="$PY" >/dev/null
fi
cmake --build build/dev -j "${JOBS:-2}" "$@"
# atomic replace: a test process that has the old module mapped keeps it intact
for so in build/dev/_core*.so; do
  cp -f "$so" "python/multicontact/.$(basename "$so").tmp" && mv -f "python/multicontact/.$(basename "$so").tmp" "python/multicontact/$(basename "$so")"
done
