#!/bin/sh
# The quadrangulate tool's default call on every mesh of CGAL's data/meshes (143 files: triangle
# meshes, quad and polygon meshes, soups, point sets, non-manifold ones): each run either writes a
# pure-quad, manifold mesh with the input's Euler characteristic (exit 0), or refuses the input by
# name (exit 1, "invalid input" on stderr); never the method's failure (exit 2), a crash or a run
# over 300 s. A refusal that names triangulate_faces is run again with --triangulate, under the
# same rule. Two runs at a time.
# usage: test_cgal_data_sweep.sh TOOL CGAL_MESHES_DIR WORKDIR
set -u
self=$(cd "$(dirname "$0")" && pwd)/$(basename "$0")
. "$(dirname "$self")/recount_off.sh"   # recount FILE: "V F Q E chi closed manifold irregular_interior short"
if [ "$1" = --one ]; then   # --one TOOL FILE [OPTION]: one run in the current directory
  tool=$2 file=$3; shift 3
  name=$(basename "$file")   # with its extension: sphere.off, sphere.ply and sphere.stl are three
  timeout 300 "$tool" "$file" "$name.out.off" --report "$name.json" --quiet "$@" > "$name.log" 2>&1
  s=$?
  if [ $s = 1 ] && [ $# = 0 ] && grep -q "triangulate_faces" "$name.log"; then exec sh "$self" --one "$tool" "$file" --triangulate; fi
  if [ $s = 1 ]; then
    if grep -q "invalid input\|cannot read" "$name.log"; then echo "refused $name: $(tail -1 "$name.log")"
    else echo "FAILED $name: exit status 1 without a message"; fi > "$name.result"
    exit 0
  fi
  if [ $s != 0 ]; then echo "FAILED $name $*: exit status $s: $(tail -1 "$name.log")" > "$name.result"; exit 0; fi
  set -- $(recount "$name.out.off")
  faces=$2 quads=$3 chi=$5 manifold=$7
  in_chi=$(grep -o '"input":{[^}]*}' "$name.json" | grep -o '"euler":[-0-9]*' | cut -d: -f2)
  if [ "$quads" = "$faces" ] && [ "$faces" -gt 0 ] && [ "$manifold" = true ] && [ "$chi" = "$in_chi" ]; then
    echo "ok $name: $faces quads, χ $chi"
  else
    echo "FAILED $name: $faces faces, $quads quads, manifold $manifold, χ $chi (input $in_chi)"
  fi > "$name.result"
  exit 0
fi
tool=$1 meshes=$2 dir=$3
mkdir -p "$dir" && cd "$dir" || exit 1
rm -f ./*.result
ls "$meshes" | grep -E '\.(off|obj|ply|stl)$' | sed "s|^|$meshes/|" | xargs -P 2 -n 1 sh "$self" --one "$tool"
cat ./*.result
ok=$(grep -c "^ok" ./*.result | awk -F: '{s+=$2} END {print s}')
refused=$(cat ./*.result | grep -c "^refused")
failed=$(cat ./*.result | grep -c "^FAILED")
echo "$ok quadrangulated, $refused refused by name, $failed failed"
[ "$failed" = 0 ] && [ "$ok" -ge 100 ]
