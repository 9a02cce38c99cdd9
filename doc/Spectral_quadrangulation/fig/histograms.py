#!/usr/bin/python3
"""Quality histograms of quad meshes (OFF): corner angles and edge lengths over their mean, one
row per mesh. usage: histograms.py OUT.png NAME=MESH.off [NAME=MESH.off ...]"""
import math, sys
import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt
sys.path.insert(0, __import__('os').path.dirname(__file__))
from render import read_off, sub, norm

items = [a.split('=', 1) for a in sys.argv[2:]]
fig, axes = plt.subplots(len(items), 2, figsize=(9, 2.6 * len(items)), squeeze=False)
for row, (name, path) in enumerate(items):
    P, F = read_off(path)
    angles, lengths = [], []
    for f in F:
        for k in range(len(f)):
            a, b, c = P[f[k - 1]], P[f[k]], P[f[(k + 1) % len(f)]]
            u, v = sub(a, b), sub(c, b)
            d = sum(u[i] * v[i] for i in range(3)) / ((norm(u) * norm(v)) or 1.)
            angles.append(math.degrees(math.acos(max(-1., min(1., d)))))
            lengths.append(norm(v))
    mean = sum(lengths) / len(lengths)
    irregular = {}
    for f in F:
        for v in f:
            irregular[v] = irregular.get(v, 0) + 1
    ax = axes[row][0]
    ax.hist(angles, bins=90, range=(0, 180), color='#4a78b5')
    ax.axvline(90, color='k', lw=0.8)
    ax.set_title('%s: quad corner angles (°), %d quads' % (name, len(F)), fontsize=9)
    ax = axes[row][1]
    ax.hist([l / mean for l in lengths], bins=60, range=(0, 3), color='#c8553d')
    ax.set_title('%s: edge length / mean' % name, fontsize=9)
fig.tight_layout()
fig.savefig(sys.argv[1], dpi=90)
