# Sourced by the tool's test scripts: the figures of an OFF polygon mesh, counted from the file.
# "V F Q E chi closed manifold irregular_interior short" of an OFF polygon mesh (short: edges
# shorter than a thousandth of the mean edge, faces of no area in all but name)
recount() { awk '
  NR==1 { next }
  NF>0 && v=="" { v=$1; f=$2; next }
  seen<v && NF>0 { x[seen+0]=$1; y[seen+0]=$2; z[seen+0]=$3; seen++; next }   # seen+0: not "" for vertex 0
  NF>0 && done<f { done++; if($1==4) q++
    for(i=2;i<=$1+1;i++) { a=$i; b=(i==$1+1)?$2:$(i+1); k=(a<b)? a" "b : b" "a; use[k]++ }
  }
  END {
    for(k in use) { e++; if(use[k]!=2) open=1; if(use[k]>2) bad=1; split(k, ab, " ");
                    deg[ab[1]]++; deg[ab[2]]++; if(use[k]==1) { border[ab[1]]=1; border[ab[2]]=1 } }
    for(i=0;i<v;i++) if(!(i in border) && deg[i]!=4) irr++
    for(k in use) { split(k, ab, " "); dx=x[ab[1]]-x[ab[2]]; dy=y[ab[1]]-y[ab[2]]; dz=z[ab[1]]-z[ab[2]]
                    len[k]=sqrt(dx*dx+dy*dy+dz*dz); total+=len[k] }
    for(k in use) if(len[k] < 1e-3*total/e) short++
    printf "%d %d %d %d %d %s %s %d %d\n", v, f, q, e, v-e+f, (open?"false":"true"), (bad?"false":"true"), irr, short
  }' "$1"; }
