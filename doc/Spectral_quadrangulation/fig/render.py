#!/usr/bin/python3
"""Renders a polygon mesh (OFF) with its edges, and optionally polylines (an OBJ of `l`
elements: the layout from `quadrangulate --complex`, or feature lines), with POV-Ray.

usage: render.py MESH.off OUT.png [--lines FILE.obj] [--lines2 FILE.obj] [--view AZIMUTH ELEVATION]
                 [--up X Y Z] [--size W H] [--no-edges] [--colour R G B]
Headless: POV-Ray is run with -D (no display)."""
import math, os, subprocess, sys, tempfile


def read_off(path):
    tokens = []
    with open(path) as f:
        for line in f:
            line = line.split('#')[0]
            tokens += line.split()
    assert tokens[0].endswith('OFF'), path
    n, m = int(tokens[1]), int(tokens[2])
    i = 4
    points = [tuple(float(t) for t in tokens[i + 3 * k:i + 3 * k + 3]) for k in range(n)]
    i += 3 * n
    faces = []
    for _ in range(m):
        k = int(tokens[i])
        faces.append([int(t) for t in tokens[i + 1:i + 1 + k]])
        i += 1 + k
    return points, faces


def read_obj_lines(path):
    points, lines = [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == 'v':
                points.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == 'l':
                lines.append([int(x) - 1 for x in t[1:]])
    return points, lines


def sub(a, b): return (a[0] - b[0], a[1] - b[1], a[2] - b[2])
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
def norm(a): return math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2)
def vec(a): return '<%.7g,%.7g,%.7g>' % a


def main():
    args = sys.argv[1:]
    mesh, out = args[0], args[1]
    opts = {'lines': None, 'lines2': None, 'view': (30., 20.), 'size': (900, 700), 'edges': True,
            'colour': (0.75, 0.82, 0.92), 'up': (0., 0., 1.)}
    i = 2
    while i < len(args):
        a = args[i]
        if a in ('--lines', '--lines2'):
            opts[a[2:]] = args[i + 1]; i += 2
        elif a == '--view':
            opts['view'] = (float(args[i + 1]), float(args[i + 2])); i += 3
        elif a == '--size':
            opts['size'] = (int(args[i + 1]), int(args[i + 2])); i += 3
        elif a == '--colour':
            opts['colour'] = tuple(float(x) for x in args[i + 1:i + 4]); i += 4
        elif a == '--up':
            opts['up'] = tuple(float(x) for x in args[i + 1:i + 4]); i += 4
        elif a == '--no-edges':
            opts['edges'] = False; i += 1
        else:
            sys.exit('render.py: unknown option ' + a)
    P, F = read_off(mesh)
    lo = [min(p[c] for p in P) for c in range(3)]
    hi = [max(p[c] for p in P) for c in range(3)]
    centre = tuple(0.5 * (lo[c] + hi[c]) for c in range(3))
    diag = norm(sub(hi, lo))
    # smooth normals: area-weighted face normals at the vertices
    N = [[0., 0., 0.] for _ in P]
    for f in F:
        for k in range(1, len(f) - 1):
            n = cross(sub(P[f[k]], P[f[0]]), sub(P[f[k + 1]], P[f[0]]))
            for v in (f[0], f[k], f[k + 1]):
                for c in range(3):
                    N[v][c] += n[c]
    N = [tuple(x / (norm(n) or 1.) for x in n) for n in N]
    az, el = (math.radians(x) for x in opts['view'])
    # the view direction in a frame whose third axis is `up`
    up = opts['up']
    up = tuple(x / norm(up) for x in up)
    e1 = cross(up, (1., 0., 0.)) if abs(up[0]) < 0.9 else cross(up, (0., 1., 0.))
    e1 = tuple(x / norm(e1) for x in e1)
    e2 = cross(up, e1)
    local = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))
    eye_dir = tuple(local[0] * e1[c] + local[1] * e2[c] + local[2] * up[c] for c in range(3))
    W, H = opts['size']
    r_edge, r_line = 0.0011 * diag, 0.0032 * diag
    s = []
    s.append('#version 3.7;\nglobal_settings { assumed_gamma 1.0 ambient_light rgb 1 }\n')
    s.append('background { rgb <1,1,1> }\n')
    # frame the mesh tightly: its extent across the view, 4 % margin
    side = cross(up, eye_dir)
    side = tuple(x / norm(side) for x in side)
    upward = cross(eye_dir, side)
    dot = lambda a, b: a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    xs, ys = [dot(p, side) for p in P], [dot(p, upward) for p in P]
    height = 1.08 * max(max(ys) - min(ys), (max(xs) - min(xs)) * H / W)
    mid_x, mid_y, mid_z = 0.5 * (max(xs) + min(xs)), 0.5 * (max(ys) + min(ys)), dot(centre, eye_dir)
    centre = tuple(mid_x * side[c] + mid_y * upward[c] + mid_z * eye_dir[c] for c in range(3))
    eye = tuple(centre[c] + 3 * diag * eye_dir[c] for c in range(3))
    # look_at last: it turns the right, up and sky vectors given before it
    s.append('camera { orthographic location %s right -x*%.7g up y*%.7g sky %s look_at %s }\n' % (
        vec(eye), height * W / H, height, vec(upward), vec(centre)))
    for k, (d, w) in enumerate([((1, 1, 2), 0.9), ((-2, 1, 1), 0.45), ((0, -2, -1), 0.3)]):
        pos = tuple(centre[c] + 10 * diag * (eye_dir[c] + 0.6 * d[c]) for c in range(3))
        s.append('light_source { %s rgb %.3g shadowless }\n' % (vec(pos), w))
    s.append('mesh2 {\n vertex_vectors { %d,\n' % len(P))
    s.append(',\n'.join(vec(p) for p in P))
    s.append('}\n normal_vectors { %d,\n' % len(N))
    s.append(',\n'.join(vec(n) for n in N))
    tris = [(f[0], f[k], f[k + 1]) for f in F for k in range(1, len(f) - 1)]
    s.append('}\n face_indices { %d,\n' % len(tris))
    s.append(',\n'.join('<%d,%d,%d>' % t for t in tris))
    s.append('}\n texture { pigment { rgb %s } finish { ambient 0.18 diffuse 0.75 specular 0.15 roughness 0.05 } }\n'
             ' double_illuminate }\n' % vec(opts['colour']))
    if opts['edges']:
        edges = set()
        for f in F:
            for k in range(len(f)):
                a, b = f[k], f[(k + 1) % len(f)]
                edges.add((min(a, b), max(a, b)))
        s.append('union {\n')
        for a, b in sorted(edges):
            if P[a] != P[b]:
                s.append(' cylinder { %s, %s, %.6g }\n' % (vec(P[a]), vec(P[b]), r_edge))
        s.append(' texture { pigment { rgb <0.12,0.14,0.2> } finish { ambient 0.4 diffuse 0.3 } } }\n')
    for key, colour, radius in (('lines', '<0.85,0.15,0.1>', r_line), ('lines2', '<0.1,0.55,0.15>', 1.2 * r_line)):
        if not opts[key]:
            continue
        LP, LL = read_obj_lines(opts[key])
        s.append('union {\n')
        for l in LL:
            for a, b in zip(l, l[1:]):
                if LP[a] != LP[b]:
                    s.append(' cylinder { %s, %s, %.6g }\n' % (vec(LP[a]), vec(LP[b]), radius))
            for a in (l[0], l[-1]):
                s.append(' sphere { %s, %.6g }\n' % (vec(LP[a]), 1.8 * radius))
        s.append(' texture { pigment { rgb %s } finish { ambient 0.35 diffuse 0.6 } } }\n' % colour)
    with tempfile.TemporaryDirectory() as tmp:
        scene = os.path.join(tmp, 'scene.pov')
        with open(scene, 'w') as f:
            f.write(''.join(s))
        r = subprocess.run(['povray', '+I' + scene, '+O' + os.path.abspath(out), '+W%d' % W, '+H%d' % H, '+A0.2',
                            '-D', '+FN', '-V', '-GA'], capture_output=True, text=True)
        if r.returncode != 0 or not os.path.exists(out):
            sys.exit('render.py: povray failed:\n' + r.stderr[-2000:])


if __name__ == '__main__':
    main()
