#!/usr/bin/env python3
"""Writes valley-fog-terrain.obj, the ground of scenes/valley-fog.toml, and prints the
[[objects]] entries of the scene's trees and lantern post, which stand on it.

Regenerate (from the repository root):

    python3 scenes/meshes/valley-fog-terrain.py > /tmp/valley-fog-objects.toml

then copy the printed entries into scenes/valley-fog.toml if the terrain or the tree list
changed. The output is deterministic (no random numbers; coordinates rounded to 1e-4).

The terrain is a closed slab, so that it can cast shadows: a displaced grid of NX x NZ
cells on top (a valley winding along x, its floor near y = 0, hills about 2.3 m high on both
sides), vertical side walls down to y = BOTTOM, and a flat bottom fanned from its centre. Every
face is counter-clockwise seen from outside; each edge is shared by exactly two triangles.
"""

import math
import os
import sys

X0, X1, NX = -8.0, 8.0, 32
Z0, Z1, NZ = -12.0, 8.0, 40
BOTTOM = -0.6


def valley_centre(x):
    return -3.0 + 0.9 * math.sin(0.3 * x + 0.4)


def height(x, z):
    d = (z - valley_centre(x)) / 2.8
    valley = 2.3 * (1.0 - math.exp(-d * d))
    bumps = 0.18 * math.sin(1.1 * x + 0.3) * math.cos(0.8 * z) + 0.1 * math.sin(
        0.7 * x - 1.3 * z + 1.0
    )
    # Smaller bumps on the valley floor, so the fog's base height lies in the low ground.
    return valley + bumps * (0.35 + 0.65 * valley / 2.3)


def r(v):
    v = round(v, 4)
    return 0.0 if v == 0 else v


def build():
    verts = []
    tris = []
    top = {}
    for j in range(NZ + 1):
        for i in range(NX + 1):
            x = X0 + (X1 - X0) * i / NX
            z = Z0 + (Z1 - Z0) * j / NZ
            top[(i, j)] = len(verts)
            verts.append((r(x), r(height(x, z)), r(z)))
    # Top: +y faces. With x to the right and z toward the viewer, (i,j) -> (i,j+1) -> (i+1,j+1)
    # turns counter-clockwise seen from above.
    for j in range(NZ):
        for i in range(NX):
            a, b = top[(i, j)], top[(i + 1, j)]
            c, d = top[(i + 1, j + 1)], top[(i, j + 1)]
            tris.append((a, d, c))
            tris.append((a, c, b))
    # The boundary ring of the top, counter-clockwise seen from above.
    ring = []
    ring += [(i, 0) for i in range(NX, 0, -1)]
    ring += [(0, j) for j in range(0, NZ)]
    ring += [(i, NZ) for i in range(0, NX)]
    ring += [(NX, j) for j in range(NZ, 0, -1)]
    bottom = []
    for key in ring:
        x, _, z = verts[top[key]]
        bottom.append(len(verts))
        verts.append((x, BOTTOM, z))
    n = len(ring)
    for k in range(n):
        t0, t1 = top[ring[k]], top[ring[(k + 1) % n]]
        b0, b1 = bottom[k], bottom[(k + 1) % n]
        # Walls face outward: the ring runs counter-clockwise seen from above.
        tris.append((t0, b0, b1))
        tris.append((t0, b1, t1))
    centre = len(verts)
    verts.append((r(0.5 * (X0 + X1)), BOTTOM, r(0.5 * (Z0 + Z1))))
    for k in range(n):
        tris.append((centre, bottom[(k + 1) % n], bottom[k]))
    return verts, tris


def check(verts, tris):
    edges = {}
    for t in tris:
        for k in range(3):
            e = (t[k], t[(k + 1) % 3])
            assert e not in edges, f"edge {e} used twice in the same direction"
            edges[e] = True
    for a, b in edges:
        assert (b, a) in edges, f"boundary edge {(a, b)}"
    vol = 0.0
    for a, b, c in tris:
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = verts[a], verts[b], verts[c]
        vol += (ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)) / 6.0
    assert vol > 0.0, vol
    return vol


# (x, z) of the trees (a trunk and a conical crown each) and of the lantern post.
TREES = [
    (-6.2, -2.0),
    (-4.6, -4.4),
    (-3.1, -1.6),
    (-1.4, -4.8),
    (-0.2, -2.1),
    (2.4, -4.9),
    (3.4, -1.3),
    (5.0, -3.9),
    (6.4, -1.6),
]
LANTERN = (1.3, -1.9)


def objects():
    out = []
    for k, (x, z) in enumerate(TREES):
        g = height(x, z)
        scale = 0.85 + 0.3 * ((k * 7) % 5) / 4.0
        out.append(
            f"""[[objects]]
name = "tree {k + 1} trunk"
cylinder = {{ radius = 0.07, height = {r(0.8 * scale)}, segments = 10 }}
rotation = [-90.0, 0.0, 0.0]
translation = [{x}, {r(g + 0.4 * scale - 0.1)}, {z}]
material = {{ diffuse = [0.32, 0.22, 0.14] }}

[[objects]]
name = "tree {k + 1} crown"
pen = {{ radius = {r(0.45 * scale)}, body_length = 0.15, tip_length = {r(1.6 * scale)}, segments = 12 }}
rotation = [-90.0, 0.0, 0.0]
translation = [{x}, {r(g + 0.5 * scale)}, {z}]
material = {{ diffuse = [0.16, 0.3, 0.16] }}
"""
        )
    x, z = LANTERN
    g = height(x, z)
    out.append(
        f"""# The lantern's post (its light hangs under the arm, at
# [{r(x + 0.3)}, {r(g + 1.0)}, {z}]).
[[objects]]
name = "lantern post"
cylinder = {{ radius = 0.05, height = 1.4, segments = 8 }}
rotation = [-90.0, 0.0, 0.0]
translation = [{x}, {r(g + 0.6)}, {z}]
material = {{ diffuse = [0.25, 0.2, 0.16] }}

[[objects]]
name = "lantern arm"
box = {{ size = [0.4, 0.05, 0.05] }}
translation = [{r(x + 0.18)}, {r(g + 1.2)}, {z}]
material = {{ diffuse = [0.25, 0.2, 0.16] }}
"""
    )
    return "\n".join(out)


def main():
    verts, tris = build()
    vol = check(verts, tris)
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "valley-fog-terrain.obj")
    with open(path, "w", newline="\n") as f:
        f.write("# The ground of scenes/valley-fog.toml: a closed slab with a displaced-grid top (a\n")
        f.write("# valley winding along x, hills on both sides). Generated by valley-fog-terrain.py\n")
        f.write("# next to it (deterministic; run it to regenerate). Same licence as the project.\n")
        f.write(f"# {len(verts)} vertices, {len(tris)} triangles, closed, faces counter-clockwise from outside.\n")
        for x, y, z in verts:
            f.write(f"v {x} {y} {z}\n")
        for a, b, c in tris:
            f.write(f"f {a + 1} {b + 1} {c + 1}\n")
    hmax = max(v[1] for v in verts)
    print(f"# {path}: {len(verts)} vertices, {len(tris)} triangles, volume {vol:.2f}, top max y {hmax}", file=sys.stderr)
    print(objects())


if __name__ == "__main__":
    main()
