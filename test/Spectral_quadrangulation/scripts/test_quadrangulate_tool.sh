#!/bin/sh
# The quadrangulate tool's options do what they say (issue 7), checked on CGAL's knot1 with
# files made here: exit statuses, the output file's counts against the --report JSON, and the
# effect of --faces, --sizing, --direction, --features, --nodes, --primal, --complex, bad files and usage.
# usage: test_quadrangulate_tool.sh TOOL MESH WORKDIR
set -u
tool=$1 mesh=$2 dir=$3
mkdir -p "$dir" && cd "$dir" || exit 1
fail=0
check() { if [ "$1" = ok ]; then echo "ok: $2"; else echo "FAILED: $2"; fail=1; fi; }
status() { "$tool" "$@" --quiet > /dev/null 2> last_stderr; echo $?; }
# OFF: "V F E" on the first line after the keyword; every face a quad; mean edge length of the
# faces whose centroid has x > 0 over that of the others
off_counts() { awk 'NR==1{next} NF>0 && n==0 {print $1, $2; n=1}' "$1"; }
all_quads() { awk 'NR==1{next} NF>0 && v==0 {v=$1; f=$2; next} v>0 && seen<v && NF>0 {seen++; next} seen==v && NF>0 && f>0 {if($1!=4) bad++; f--} END {print bad+0}' "$1"; }
edge_ratio() { awk 'NR==1{next} NF>0 && v==0 {v=$1; f=$2; next}
  seen<v && NF>0 {x[seen]=$1; y[seen]=$2; z[seen]=$3; seen++; next}
  NF>0 && f>0 { f--; c=0; for(i=2;i<=$1+1;i++) c+=x[$i]; side=(c>0);
    for(i=2;i<=$1+1;i++){ a=$i; b=(i==$1+1)?$2:$(i+1); d=sqrt((x[a]-x[b])^2+(y[a]-y[b])^2+(z[a]-z[b])^2); L[side]+=d; n[side]++ } }
  END { printf "%.3f\n", (L[1]/n[1])/(L[0]/n[0]) }' "$1"; }
json() { grep -o "\"$2\":[^,}]*" "$1" | head -1 | cut -d: -f2; }

# the default call, with its report checked against the file it wrote
s=$(status "$mesh" default.off --report default.json)
check "$([ "$s" = 0 ] && echo ok)" "default run exits 0 (got $s)"
set -- $(off_counts default.off); V0=$1 F0=$2
check "$([ "$(all_quads default.off)" = 0 ] && echo ok)" "default output: every face a quad"
for key in input.vertices input.faces input.euler output.vertices output.faces output.quads output.irregular_interior \
           output.irregular_boundary output.euler output.closed output.manifold output.min_scaled_jacobian \
           output.angle_deviation_mean output.angle_deviation_p95 output.edge_length_cv output.hausdorff_relative \
           layout.patches layout.irregular_nodes layout.eigenvalue layout.e_square layout.iterations seconds.operators \
           seconds.eigenfunctions seconds.selection seconds.parameterization seconds.extraction seconds.total peak_memory_mb; do
  section=${key%%.*} name=${key#*.}
  if [ "$section" = "$key" ]; then found=$(json default.json "$key")
  else found=$(grep -o "\"$section\":{[^}]*}" default.json | grep -o "\"$name\":[^,}]*" | head -1); fi
  check "$([ -n "$found" ] && echo ok)" "report has $key"
done
out=$(grep -o '"output":{[^}]*}' default.json)
check "$([ "$(echo "$out" | grep -o '"vertices":[0-9]*' | cut -d: -f2)" = "$V0" ] && echo ok)" "report output.vertices = the file's ($V0)"
check "$([ "$(echo "$out" | grep -o '"faces":[0-9]*' | cut -d: -f2)" = "$F0" ] && echo ok)" "report output.faces = the file's ($F0)"
check "$([ "$(echo "$out" | grep -o '"quads":[0-9]*' | cut -d: -f2)" = "$F0" ] && echo ok)" "report output.quads = the file's quads"

# --faces changes the count (within 15 % of the request)
s=$(status "$mesh" faces.off --faces 1000)
set -- $(off_counts faces.off); F1=$2
check "$([ "$s" = 0 ] && [ "$F1" -ne "$F0" ] && [ "$F1" -ge 850 ] && [ "$F1" -le 1150 ] && echo ok)" "--faces 1000 gives $F1 faces (default $F0)"

# --sizing: half the size where x > 0 gives shorter edges there
awk 'NR==1{next} NF>0 && v==0 {v=$1; next} seen<v && NF>0 {print ($1>0 ? 0.5 : 1.0); seen++}' "$mesh" > sizing.txt
s=$(status "$mesh" sizing.off --sizing sizing.txt)
r0=$(edge_ratio default.off) r1=$(edge_ratio sizing.off)
check "$([ "$s" = 0 ] && awk -v a="$r1" -v b="$r0" 'BEGIN{exit !(a < 0.8 * b)}' && echo ok)" "--sizing: edge length ratio x>0 / x<0 $r1 (default $r0)"

# --direction FILE, --features FILE, --nodes FILE turn the constrained eigenproblem on
awk 'NR==1{next} NF>0 && v==0 {v=$1; next} seen<v && NF>0 {print 0, 0, 1; seen++}' "$mesh" > direction.txt
s=$(status "$mesh" direction.off --direction direction.txt --report direction.json)
check "$([ "$s" = 0 ] && [ "$(json direction.json constrained)" = true ] && echo ok)" "--direction FILE: constrained"
awk 'NR==1{next} NF>0 && v==0 {v=$1; f=$2; next} seen<v && NF>0 {seen++; next} done<20 && NF>0 {print $2, $3; print $3, $4; done++}' "$mesh" > features.txt
s=$(status "$mesh" features.off --features features.txt --report features.json)
fe=$(json features.json feature_edges)
check "$([ "$s" = 0 ] && [ "${fe:-0}" -gt 0 ] && echo ok)" "--features FILE: $fe feature edges"
printf '0\n100\n' > nodes.txt
s=$(status "$mesh" nodes.off --nodes nodes.txt --report nodes.json)
check "$([ "$s" = 0 ] && [ "$(json nodes.json constrained)" = true ] && echo ok)" "--nodes FILE: constrained"

# --complex: the layout's lines on the output's points (closed: 2 lines a cell); --primal changes the layout
count_lines() { awk -v k="$2" '$1==k {n++} END {print n+0}' "$1"; }
on_output() { awk 'FNR==NR { if(FNR>1 && NF==3) p[$1" "$2" "$3]=1; next } $1=="v" { n++; if(!(($2" "$3" "$4) in p)) bad++ } END { print n+0, bad+0 }' "$1" "$2"; }
s=$(status "$mesh" complex.off --faces 1000 --complex complex.obj --report complex.json)
P=$(grep -o '"layout":{[^}]*}' complex.json | grep -o '"patches":[0-9]*' | cut -d: -f2)
set -- $(on_output complex.off complex.obj)
check "$([ "$s" = 0 ] && [ "$(count_lines complex.obj l)" = $((2 * P)) ] && [ "$1" -gt 0 ] && [ "$2" = 0 ] && echo ok)" \
  "--complex FILE.obj: $(count_lines complex.obj l) lines for $P patches, $2 of $1 points off the output's vertices"
s=$(status "$mesh" complex.off --faces 1000 --complex complex.txt)
check "$([ "$s" = 0 ] && [ "$(wc -l < complex.txt)" = $((2 * P)) ] && echo ok)" "--complex FILE (polylines text): one line per layout line"
s=$(status "$mesh" primal.off --faces 1000 --primal --complex primal.obj --report primal.json)
Pp=$(grep -o '"layout":{[^}]*}' primal.json | grep -o '"patches":[0-9]*' | cut -d: -f2)
set -- $(off_counts primal.off); Fp=$2
check "$([ "$s" = 0 ] && [ "$(all_quads primal.off)" = 0 ] && [ "$Fp" = $((9 * Pp)) ] && ! cmp -s primal.obj complex.obj && echo ok)" \
  "--primal: $Pp cells of 9 quads ($Fp faces), layout lines differ from the quasi-dual's"
check "$([ "$(count_lines primal.obj l)" = $((2 * Pp)) ] && echo ok)" "--primal --complex: 2 arcs a cell"

# invalid input: exit 1 and no output file
printf '1\n2\n' > short.txt
s=$(status "$mesh" bad1.off --sizing short.txt)
check "$([ "$s" = 1 ] && [ ! -e bad1.off ] && echo ok)" "a sizing file of the wrong length: exit 1, nothing written (got $s)"
printf '0 0\n' > not_an_edge.txt
s=$(status "$mesh" bad2.off --features not_an_edge.txt)
check "$([ "$s" = 1 ] && [ ! -e bad2.off ] && echo ok)" "a feature pair that is not an edge: exit 1 (got $s)"
s=$(status no_such_file.off bad4.off)
check "$([ "$s" = 1 ] && [ ! -e bad4.off ] && echo ok)" "a missing input file: exit 1 (got $s)"
s=$(status "$mesh" bad5.off --no-such-option)
check "$([ "$s" = 64 ] && echo ok)" "an unknown option: exit 64 (got $s)"
s=$(status "$mesh" bad6.off --faces 10 --patches 3)
check "$([ "$s" = 64 ] && echo ok)" "two sizes: exit 64 (got $s)"
exit $fail
