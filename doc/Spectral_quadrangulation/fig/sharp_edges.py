#!/usr/bin/python3
"""Writes the edges of a triangle mesh (OFF) whose dihedral angle exceeds ANGLE degrees as an OBJ
of `l` elements (for render.py --lines2). usage: sharp_edges.py MESH.off ANGLE OUT.obj"""
import math, sys
sys.path.insert(0, __import__('os').path.dirname(__file__))
from render import read_off, sub, cross, norm

P, F = read_off(sys.argv[1])
limit = math.radians(float(sys.argv[2]))
normal = []
for f in F:
    n = cross(sub(P[f[1]], P[f[0]]), sub(P[f[2]], P[f[0]]))
    normal.append(tuple(x / (norm(n) or 1.) for x in n))
faces_of = {}
for i, f in enumerate(F):
    for k in range(3):
        a, b = f[k], f[(k + 1) % 3]
        faces_of.setdefault((min(a, b), max(a, b)), []).append(i)
with open(sys.argv[3], 'w') as out:
    for p in P:
        out.write('v %.9g %.9g %.9g\n' % p)
    for (a, b), fs in sorted(faces_of.items()):
        if len(fs) != 2:
            continue
        c = sum(normal[fs[0]][j] * normal[fs[1]][j] for j in range(3))
        if math.acos(max(-1., min(1., c))) > limit:
            out.write('l %d %d\n' % (a + 1, b + 1))
