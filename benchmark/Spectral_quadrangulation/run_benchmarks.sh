#!/usr/bin/env bash
# Runs the benchmark harness on the standard meshes that exist here (CGAL's data set in
# build/data, and ../shared/data when present), one process per mesh so that peak_memory_mb is
# each mesh's own; prints one JSON line per mesh, then the table next to Huang et al. 2008,
# Table 1. With --scaling [LEVELS] (default 4), also the pipeline on fandisk Loop-subdivided
# 0..LEVELS times (6475 → 1.66M vertices at 4) and the fitted growth exponent.
# usage: benchmark/Spectral_quadrangulation/run_benchmarks.sh [--scaling [LEVELS]] [build-dir]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
scaling=-1
if [ "${1:-}" = --scaling ]; then
  shift; scaling=4
  if [[ "${1:-}" =~ ^[0-9]+$ ]]; then scaling=$1; shift; fi
fi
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
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for f in "${meshes[@]}"; do "$exe" "$f" | tee -a "$out"; done
if [ "$scaling" -ge 0 ]; then "$exe" --scaling "$build/data/meshes/fandisk.off" "$scaling" | tee -a "$out"; fi
echo
/usr/bin/python3 "$root/benchmark/Spectral_quadrangulation/table.py" "$out"
