#!/bin/sh
# The quadrangulate tool on every mesh of the benchmark set that is here (issue 7): exit status 0,
# a pure-quad, manifold output with the input's Euler characteristic, and a --report whose counts
# agree with the written file, recounted here: vertices, faces, quads, unique edges → χ, closed
# (every edge in two faces), manifold edges (none in more than two), interior vertices of
# valence ≠ 4; and no edge shorter than a thousandth of the mean edge (beetle had eight: border
# points squeezed together at convex corners of its holes).
# usage: test_benchmark_set.sh TOOL CGAL_MESHES_DIR [SHARED_DATA_DIR] WORKDIR
set -u
tool=$1 cgal=$2
if [ $# -ge 4 ]; then shared=$3 dir=$4; else shared= dir=$3; fi
mkdir -p "$dir" && cd "$dir" || exit 1
fail=0 count=0
check() { if [ "$1" = ok ]; then echo "ok: $2"; else echo "FAILED: $2"; fail=1; fi; }
. "$(dirname "$0")/recount_off.sh"   # recount FILE: "V F Q E chi closed manifold irregular_interior short"
json() { grep -o "\"$2\":{[^}]*}" "$1" | grep -o "\"$3\":[^,}]*" | head -1 | cut -d: -f2; }
for f in "$cgal/elephant.off" "$cgal/fandisk.off" "$cgal/bunny00.off" "$cgal/refined_elephant.off" \
         ${shared:+"$shared/rocker-arm.off" "$shared/gargoyle.off" "$shared/pegasus.off" "$shared/beetle.off" "$shared/joint.off"}; do
  [ -f "$f" ] || continue
  name=$(basename "$f" .off)
  "$tool" "$f" "$name.off" --report "$name.json" --quiet 2> "$name.stderr"
  s=$?
  check "$([ $s = 0 ] && [ -f "$name.off" ] && echo ok)" "$name: exit status $s"
  [ $s = 0 ] || { cat "$name.stderr"; continue; }
  count=$((count + 1))
  set -- $(recount "$name.off")
  V=$1 F=$2 Q=$3 chi=$5 closed=$6 manifold=$7 irr=$8 short=$9
  check "$([ "$Q" = "$F" ] && [ "$manifold" = true ] && echo ok)" "$name: $F faces, all quads ($Q), manifold edges"
  check "$([ "$(json "$name.json" output vertices)" = "$V" ] && [ "$(json "$name.json" output faces)" = "$F" ] &&
            [ "$(json "$name.json" output quads)" = "$Q" ] && echo ok)" "$name: report vertices/faces/quads = the file's ($V/$F/$Q)"
  check "$([ "$(json "$name.json" output euler)" = "$chi" ] && [ "$(json "$name.json" input euler)" = "$chi" ] && echo ok)" \
        "$name: χ $chi in the file, the report's output and input"
  check "$([ "$(json "$name.json" output closed)" = "$closed" ] && echo ok)" "$name: closed = $closed in both"
  check "$([ "$short" = 0 ] && echo ok)" "$name: $short edges shorter than a thousandth of the mean"
  check "$([ "$(json "$name.json" output irregular_interior)" = "$irr" ] && echo ok)" "$name: $irr irregular interior vertices in both"
  for key in output.min_scaled_jacobian output.angle_deviation_mean output.angle_deviation_p95 output.edge_length_cv \
             output.hausdorff_relative layout.patches layout.irregular_nodes layout.eigenvalue layout.e_square \
             layout.iterations seconds.total; do
    check "$([ -n "$(json "$name.json" "${key%%.*}" "${key#*.}")" ] && echo ok)" "$name: report has $key"
  done
  check "$(grep -q '"peak_memory_mb":[0-9]' "$name.json" && echo ok)" "$name: report has peak_memory_mb"
done
check "$([ $count -ge 2 ] && echo ok)" "$count meshes of the benchmark set run"
exit $fail
