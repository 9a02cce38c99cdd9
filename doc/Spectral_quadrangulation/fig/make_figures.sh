#!/bin/sh
# Makes the manual's figures from real runs of the quadrangulate tool, rendered headlessly by
# POV-Ray (Debian's povray) and plotted by matplotlib (python3-matplotlib).
# usage: doc/Spectral_quadrangulation/fig/make_figures.sh [BUILD_DIR]   (writes the PNGs beside it)
# The meshes: CGAL's data set in BUILD_DIR/data; ../shared/data when it is there (torus, face).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build=${1:-$root/build}
tool=${SQ_TOOL:-$build/examples/Spectral_quadrangulation/quadrangulate}
cgal=$build/data/meshes
shared=$root/../shared/data
py=/usr/bin/python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() { "$tool" "$@" --quiet; }
render() { $py "$here/render.py" "$@"; }

# the quasi-dual complex over the elephant and its quads (the default call)
run "$cgal/elephant.off" "$work/elephant.off" --complex "$work/elephant.obj"
render "$work/elephant.off" "$here/elephant_complex.png" --lines "$work/elephant.obj" --up 0 1 0 --view 200 15
# the same size, primal cells (knot1): one figure each
run "$cgal/knot1.off" "$work/knot_qd.off" --faces 2500 --complex "$work/knot_qd.obj"
run "$cgal/knot1.off" "$work/knot_pr.off" --faces 2500 --primal --complex "$work/knot_pr.obj"
render "$work/knot_qd.off" "$here/knot_quasi_dual.png" --lines "$work/knot_qd.obj" --view 30 30 --size 600 500
render "$work/knot_pr.off" "$here/knot_primal.png" --lines "$work/knot_pr.obj" --view 30 30 --size 600 500
# a sizing field: half the edge length on the front half of the elephant (x above the middle)
awk 'NR==1{next} NF>0 && v==0 {v=$1; next} seen<v && NF>0 {x[seen]=$1; if(seen==0||$1<lo)lo=$1; if(seen==0||$1>hi)hi=$1; seen++}
     END {for(i=0;i<v;i++) print (x[i] > 0.5*(lo+hi) ? 0.5 : 1.0)}' "$cgal/elephant.off" > "$work/sizing.txt"
run "$cgal/elephant.off" "$work/elephant_sizing.off" --faces 4000 --sizing "$work/sizing.txt"
render "$work/elephant_sizing.off" "$here/elephant_sizing.png" --up 0 1 0 --view 0 10
# feature alignment on fandisk: detected sharp edges (green) and the layout (red)
run "$cgal/fandisk.off" "$work/fandisk.off" --faces 6000 --features 60 --complex "$work/fandisk.obj"
$py "$here/sharp_edges.py" "$cgal/fandisk.off" 60 "$work/fandisk_sharp.obj"
render "$work/fandisk.off" "$here/fandisk_features.png" --lines "$work/fandisk.obj" --lines2 "$work/fandisk_sharp.obj" --view 200 30
# orientation on a torus (axis z, R = 1): a field at 0°, 20° and 45° from the parallels
if [ -f "$shared/torus.off" ]; then
  for a in 0 20 45; do
    awk -v a="$a" 'NR==1{next} NF>0 && v==0 {v=$1; next} seen<v && NF>0 { seen++
         t = a * 3.14159265358979 / 180; u = atan2($2, $1); w = atan2($3, sqrt($1*$1 + $2*$2) - 1)
         printf "%.9g %.9g %.9g\n", -sin(u)*cos(t) - sin(w)*cos(u)*sin(t), cos(u)*cos(t) - sin(w)*sin(u)*sin(t), cos(w)*sin(t) }' \
      "$shared/torus.off" > "$work/torus_$a.txt"
    run "$shared/torus.off" "$work/torus_$a.off" --faces 3000 --direction "$work/torus_$a.txt" --complex "$work/torus_$a.obj"
    render "$work/torus_$a.off" "$here/torus_$a.png" --lines "$work/torus_$a.obj" --view 0 90 --size 500 500
  done
fi
# a mesh with border: the face scan
if [ -f "$shared/face.off" ]; then
  run "$shared/face.off" "$work/face.off" --faces 3000 --complex "$work/face.obj"
  render "$work/face.off" "$here/face_border.png" --lines "$work/face.obj" --up 0 1 0 --view 180 0 --size 600 700
fi
# quality histograms of the default runs
$py "$here/histograms.py" "$here/quality_histograms.png" elephant="$work/elephant.off" fandisk="$work/fandisk.off"
ls -la "$here"/*.png
