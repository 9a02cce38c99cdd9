#!/usr/bin/env bash
# Configures and builds the package (Release, -O2) in ./build, with CGAL's data set unpacked
# into build/data so that CGAL::data_file_path("meshes/...") works.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-$(nproc)}
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$JOBS"
