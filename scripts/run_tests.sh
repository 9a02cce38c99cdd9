#!/usr/bin/env bash
# Installs the dependencies, builds and runs the whole test suite, then the entry point's tests
# (bad input, cancellation, components, borders) once more under AddressSanitizer and
# UndefinedBehaviorSanitizer (built at -O0: a third of the -O2 compile time).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_debian.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure
JOBS=${JOBS:-$(nproc)}
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-O0 -DSQ_SANITIZE=ON \
      -DSQ_BUILD_BENCHMARKS=OFF -DCGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE=TRUE > /dev/null
cmake --build build-sanitize -j"$JOBS" --target test_quadrangulation
CGAL_DATA_DIR="$PWD/build-sanitize/data" build-sanitize/test/Spectral_quadrangulation/test_quadrangulation \
  --report_level=short \
  --run_test=api/bad_input_end_to_end,bad_input_is_refused_and_the_mesh_kept,visitor_sees_every_stage_and_can_cancel,meshes_with_border,several_components_one_by_one
