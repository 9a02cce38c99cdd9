#!/usr/bin/env bash
# Runs the benchmark harness on the standard meshes that exist here (CGAL's data set in
# build/data, and ../shared/data when present); prints one JSON line per mesh.
# usage: benchmark/Spectral_quadrangulation/run_benchmarks.sh [build-dir]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build}"
exe="$build/benchmark/Spectral_quadrangulation/benchmark_spectral_quadrangulation"
[ -x "$exe" ] || cmake --build "$build" --target benchmark_spectral_quadrangulation
meshes=()
for m in elephant fandisk bunny00 refined_elephant; do
  f="$build/data/meshes/$m.off"; [ -f "$f" ] && meshes+=("$f")
done
for m in rocker-arm gargoyle pegasus beetle joint; do
  f="$root/../shared/data/$m.off"; [ -f "$f" ] && meshes+=("$f")
done
# one process per mesh, so that peak_memory_mb is each mesh's own
for f in "${meshes[@]}"; do "$exe" "$f"; done
