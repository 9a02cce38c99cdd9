#!/bin/sh
# Builds the manual with doxygen and fails on any warning, on a figure the manual names that is
# missing from fig/, or on a figure in fig/ the manual does not show.
# usage: check_doxygen.sh OUTPUT_DIR   (CTest entry doc_doxygen)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=$1
mkdir -p "$out"
cd "$here"
SQ_DOC_OUTPUT=$out doxygen Doxyfile
fail=0
if [ -s "$out/doxygen_warnings.txt" ]; then
  echo "doxygen warnings:"; cat "$out/doxygen_warnings.txt"; fail=1
fi
for f in $(grep -o '\\image html [^ ]*' Spectral_quadrangulation.txt | awk '{print $3}'); do
  [ -f "fig/$f" ] || { echo "missing figure fig/$f"; fail=1; }
done
for f in fig/*.png; do
  grep -q "image html $(basename "$f")" Spectral_quadrangulation.txt || { echo "figure $f is not in the manual"; fail=1; }
done
[ -f "$out/html/index.html" ] || { echo "no html/index.html"; fail=1; }
[ $fail = 0 ] && echo "doxygen: no warnings, $(ls fig/*.png | wc -l) figures, $(ls "$out/html" | wc -l) HTML files"
exit $fail
