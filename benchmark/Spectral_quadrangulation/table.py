#!/usr/bin/python3
"""Reads the harness's JSON lines (stdin or files) and prints a Markdown table: each mesh's sizes,
quality and seconds per stage next to Huang et al. 2008, Table 1 (1.8 GHz Core 2, UMFPACK),
scaled linearly by vertex count from the paper's model of the same name, else from the one
nearest in size. Lines of a --scaling run (file names ending in @loopK) get a second table and
the fitted growth exponent of the total time, t ~ V^k (least squares on the logarithms).
usage: table.py [FILE ...]"""
import fileinput, json, math, os

# model: (vertices, output vertices, MSC seconds, parameterization seconds)
PAPER = {'car': (2818, 3360, 0.65, 2.28), 'rocker-arm': (9405, 9301, 2.32, 19.08),
         'elephant': (18074, 18173, 4.57, 51.19), 'pegasus': (23930, 16693, 5.84, 83.57)}


def paper_row(name, v):
    key = name if name in PAPER else min(PAPER, key=lambda k: abs(math.log(PAPER[k][0] / v)))
    pv, _, msc, par = PAPER[key]
    return key, msc * v / pv, par * v / pv


def fmt(x, digits=2):
    return '–' if x is None else ('%.*f' % (digits, x))


rows, scaling = [], []
for line in fileinput.input():
    line = line.strip()
    if not line.startswith('{'):
        continue
    r = json.loads(line)
    if 'error' in r:
        print('<!-- %s: %s -->' % (r.get('mesh'), r['error']))
        continue
    (scaling if '@loop' in r['input']['file'] else rows).append(r)

print('| mesh | V | quads | irregular | inverted | Hausdorff | operators | eigen + selection | constrained | '
      'param. + extraction | total | paper MSC | paper param. | memory |')
print('|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|')
for r in rows:
    name = os.path.splitext(os.path.basename(r['input']['file']))[0]
    v, s, o = r['input']['vertices'], r['seconds'], r['output']
    key, msc, par = paper_row(name, v)
    scaled = '' if key == name and PAPER[key][0] == v else ' (%s×%.2f)' % (key, v / PAPER[key][0])
    print('| %s | %d | %d | %d | %d | %s %% | %s | %s | %s | %s | %s | %s%s | %s | %s MB |' % (
        name, v, o['quads'], o['irregular_interior'], o['inverted_quads'], fmt(100 * (o['hausdorff_relative'] or 0), 2),
        fmt(s['operators']), fmt(s['eigenfunctions'] + s['selection']), fmt(s['constrained']),
        fmt(s['parameterization'] + s['extraction']), fmt(s['total']), fmt(msc), scaled, fmt(par),
        fmt(r.get('peak_memory_mb'), 0)))

if scaling:
    print()
    print('| mesh | V | quads | operators | eigen + selection | param. + extraction | total | memory |')
    print('|---|---:|---:|---:|---:|---:|---:|---:|')
    for r in scaling:
        s = r['seconds']
        print('| %s | %d | %d | %s | %s | %s | %s | %s MB |' % (
            os.path.basename(r['input']['file']), r['input']['vertices'], r['output']['quads'], fmt(s['operators']),
            fmt(s['eigenfunctions'] + s['selection']), fmt(s['parameterization'] + s['extraction']), fmt(s['total']),
            fmt(r.get('peak_memory_mb'), 0)))
    pts = [(math.log(r['input']['vertices']), math.log(r['seconds']['total'])) for r in scaling if r['seconds']['total'] > 0]
    if len(pts) >= 2:
        mx = sum(p[0] for p in pts) / len(pts)
        my = sum(p[1] for p in pts) / len(pts)
        k = sum((p[0] - mx) * (p[1] - my) for p in pts) / sum((p[0] - mx) ** 2 for p in pts)
        print()
        print('fitted growth of the total time: t ~ V^%.2f over %d sizes (%d to %d vertices)' % (
            k, len(pts), scaling[0]['input']['vertices'], scaling[-1]['input']['vertices']))
