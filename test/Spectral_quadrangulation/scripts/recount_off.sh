# Sourced by the tool's test scripts: the figures of an OFF polygon mesh, counted from the file.
# "V F Q E chi closed manifold irregular_interior" of an OFF polygon mesh
recount() { awk '
  NR==1 { next }
  NF>0 && v=="" { v=$1; f=$2; next }
  seen<v && NF>0 { seen++; next }
  NF>0 && done<f { done++; if($1==4) q++
    for(i=2;i<=$1+1;i++) { a=$i; b=(i==$1+1)?$2:$(i+1); k=(a<b)? a" "b : b" "a; use[k]++ }
  }
  END {
    for(k in use) { e++; if(use[k]!=2) open=1; if(use[k]>2) bad=1; split(k, ab, " ");
                    deg[ab[1]]++; deg[ab[2]]++; if(use[k]==1) { border[ab[1]]=1; border[ab[2]]=1 } }
    for(x=0;x<v;x++) if(!(x in border) && deg[x]!=4) irr++
    printf "%d %d %d %d %d %s %s %d\n", v, f, q, e, v-e+f, (open?"false":"true"), (bad?"false":"true"), irr
  }' "$1"; }
