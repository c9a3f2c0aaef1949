#!/usr/bin/env python3
"""Writes the example robots' mesh files (small closed prisms and boxes, in metres, each in its
link's frame) as binary STL and OBJ, the formats vendors ship. Run from this folder; the output
is committed, so this only documents how the files were made."""
import math
import os
import struct


def box(sx, sy, sz, c=(0.0, 0.0, 0.0)):
    v = [(c[0] + sx * (i - 0.5), c[1] + sy * (j - 0.5), c[2] + sz * (k - 0.5))
         for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    # vertex index = 4 i + 2 j + k; faces counter-clockwise seen from outside
    q = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return v, [t for a, b, cc, d in q for t in ((a, b, cc), (a, cc, d))]


def prism(r, length, sides, axis='z', c=(0.0, 0.0, 0.0)):
    """A closed regular prism around `axis` through c, circumscribing a cylinder of radius r."""
    rr = r / math.cos(math.pi / sides)
    ring = [(rr * math.cos(2 * math.pi * i / sides), rr * math.sin(2 * math.pi * i / sides)) for i in range(sides)]
    v = [(x, y, -length / 2) for x, y in ring] + [(x, y, length / 2) for x, y in ring] + [(0, 0, -length / 2), (0, 0, length / 2)]
    f = []
    for i in range(sides):
        j = (i + 1) % sides
        f += [(i, j, sides + j), (i, sides + j, sides + i), (2 * sides, j, i), (2 * sides + 1, sides + i, sides + j)]
    perm = {'z': lambda p: p, 'x': lambda p: (p[2], p[0], p[1]), 'y': lambda p: (p[1], p[2], p[0])}[axis]
    v = [tuple(a + b for a, b in zip(perm(p), c)) for p in v]
    return v, f


def join(*parts):
    v, f = [], []
    for pv, pf in parts:
        o = len(v)
        v += pv
        f += [(a + o, b + o, c + o) for a, b, c in pf]
    return v, f


def write_stl(path, mesh):
    v, f = mesh
    with open(path, 'wb') as out:
        out.write(b'vantage example robot mesh'.ljust(80, b' '))
        out.write(struct.pack('<I', len(f)))
        for t in f:
            a, b, c = (v[i] for i in t)
            u = [b[k] - a[k] for k in range(3)]
            w = [c[k] - a[k] for k in range(3)]
            n = (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])
            ln = math.sqrt(sum(x * x for x in n)) or 1.0
            out.write(struct.pack('<3f', *(x / ln for x in n)))
            for p in (a, b, c):
                out.write(struct.pack('<3f', *p))
            out.write(b'\0\0')


def write_obj(path, mesh):
    v, f = mesh
    with open(path, 'w') as out:
        out.write('# vantage example robot mesh, metres\n')
        for p in v:
            out.write('v %.6g %.6g %.6g\n' % p)
        for a, b, c in f:
            out.write('f %d %d %d\n' % (a + 1, b + 1, c + 1))


def main():
    arm = 'rover_arm_description/meshes'
    head = 'pantilt_rover_description/meshes'
    os.makedirs(arm, exist_ok=True)
    os.makedirs(head, exist_ok=True)
    # Rover with a 6-DOF arm (frames: see rover_arm.urdf).
    write_stl(f'{arm}/base.stl', join(box(0.50, 0.40, 0.22, (0, 0, 0.16)), box(0.16, 0.16, 0.05, (0.12, 0, 0.295))))
    write_stl(f'{arm}/mast.stl', prism(0.06, 0.45, 12, 'z', (0, 0, 0.225)))
    write_obj(f'{arm}/shoulder.obj', prism(0.055, 0.12, 12, 'z', (0, 0, 0.05)))
    write_stl(f'{arm}/upper_arm.stl', prism(0.045, 0.30, 12, 'x', (0.16, 0, 0)))
    write_stl(f'{arm}/forearm.stl', prism(0.038, 0.22, 12, 'x', (0.11, 0, 0)))
    write_obj(f'{arm}/wrist.obj', prism(0.035, 0.07, 10, 'y', (0, 0, 0)))
    write_stl(f'{arm}/camera.stl', box(0.04, 0.10, 0.035, (-0.02, 0, 0)))
    # Rover with a pan-tilt head: the same base, a taller mast, a head.
    write_stl(f'{head}/base.stl', box(0.46, 0.38, 0.20, (0, 0, 0.15)))
    write_stl(f'{head}/mast.stl', prism(0.045, 0.65, 10, 'z', (0, 0, 0.325)))
    write_obj(f'{head}/pan.obj', prism(0.05, 0.06, 12, 'z', (0, 0, 0.03)))
    write_stl(f'{head}/head.stl', box(0.07, 0.16, 0.06, (0.01, 0, 0)))


if __name__ == '__main__':
    main()
