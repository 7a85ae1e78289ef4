#!/usr/bin/env python3
"""Write assets/scenes/two-rooms.glb: two rooms of different colours joined by a doorway.

The rooms stand side by side along x: the warm room x in [-6, 0], the cool room x in
[0, 6], both y in [0, 3] (floor to ceiling) and z in [-3, 3]. The wall between them is
0.2 thick (x in [-0.1, 0.1]) with a doorway z in [-0.8, 0.8], y in [0, 2.2]. Every
surface faces into the room it belongs to, each room with its own wall, floor and
ceiling colours, so that a reflection shows which room it sees.

Standard library only: `python3 scripts/two-rooms.py` rewrites the file byte for byte.
"""

import json
import os
import struct
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "assets", "scenes", "two-rooms.glb")

# name: linear RGB base colour
MATERIALS = {
    "warm wall": (0.60, 0.22, 0.10),
    "warm floor": (0.30, 0.18, 0.10),
    "cool wall": (0.10, 0.28, 0.55),
    "cool floor": (0.10, 0.22, 0.22),
    "ceiling": (0.75, 0.75, 0.72),
    "door frame": (0.85, 0.80, 0.65),
}


def quad(corner, u, v, normal):
    """Two triangles of the parallelogram corner + [0, 1] u + [0, 1] v, facing `normal`."""
    p = [corner,
         tuple(c + a for c, a in zip(corner, u)),
         tuple(c + a + b for c, a, b in zip(corner, u, v)),
         tuple(c + b for c, b in zip(corner, v))]
    cross = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    flip = sum(c * n for c, n in zip(cross, normal)) < 0
    tris = [(0, 2, 1), (0, 3, 2)] if flip else [(0, 1, 2), (0, 2, 3)]
    return p, normal, tris


def box_x(x0, x1, z0, z1, y0, y1, normal):
    """A wall at x = x0 (x0 == x1) spanning z and y, facing `normal`."""
    return quad((x0, y0, z0), (0, 0, z1 - z0), (0, y1 - y0, 0), normal)


def room(x0, x1, inner_x, wall, floor):
    """One room's surfaces: floor, ceiling, the outer wall at x0, the long walls at z = +-3,
    and its side of the dividing wall at inner_x (with the doorway cut out)."""
    sign = 1 if x1 > x0 else -1
    lo, hi = min(x0, x1), max(x0, x1)
    parts = [
        (floor, quad((lo, 0, -3), (hi - lo, 0, 0), (0, 0, 6), (0, 1, 0))),
        ("ceiling", quad((lo, 3, -3), (hi - lo, 0, 0), (0, 0, 6), (0, -1, 0))),
        (wall, box_x(x0, x0, -3, 3, 0, 3, (sign, 0, 0))),
        (wall, quad((lo, 0, -3), (hi - lo, 0, 0), (0, 3, 0), (0, 0, 1))),
        (wall, quad((lo, 0, 3), (hi - lo, 0, 0), (0, 3, 0), (0, 0, -1))),
    ]
    n = (-sign, 0, 0)
    # The dividing wall's face in this room, around the doorway.
    parts += [
        (wall, box_x(inner_x, inner_x, -3, -0.8, 0, 3, n)),
        (wall, box_x(inner_x, inner_x, 0.8, 3, 0, 3, n)),
        (wall, box_x(inner_x, inner_x, -0.8, 0.8, 2.2, 3, n)),
    ]
    return parts


def doorway():
    """The doorway's jambs, lintel and threshold, facing into the opening."""
    return [
        ("door frame", quad((-0.1, 0, -0.8), (0.2, 0, 0), (0, 2.2, 0), (0, 0, 1))),
        ("door frame", quad((-0.1, 0, 0.8), (0.2, 0, 0), (0, 2.2, 0), (0, 0, -1))),
        ("door frame", quad((-0.1, 2.2, -0.8), (0.2, 0, 0), (0, 0, 1.6), (0, -1, 0))),
        ("door frame", quad((-0.1, 0, -0.8), (0.2, 0, 0), (0, 0, 1.6), (0, 1, 0))),
    ]


def build():
    parts = room(-6, -0.1, -0.1, "warm wall", "warm floor") + room(6, 0.1, 0.1, "cool wall", "cool floor")
    parts += doorway()
    names = list(MATERIALS)
    # One primitive a material: positions, normals, indices.
    prims = {m: ([], [], []) for m in names}
    for m, (points, normal, tris) in parts:
        pos, nor, idx = prims[m]
        base = len(pos)
        pos += points
        nor += [normal] * 4
        idx += [base + i for t in tris for i in t]
    blob = bytearray()
    views, accessors, primitives = [], [], []

    def add(data, fmt, count, kind, comp, target, minmax=None):
        """Append `data` (flat, packed as `fmt`) as a view and an accessor of `count`."""
        while len(blob) % 4:
            blob.append(0)
        offset = len(blob)
        blob.extend(struct.pack("<" + fmt * len(data), *data))
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob) - offset, "target": target})
        acc = {"bufferView": len(views) - 1, "componentType": comp, "count": count, "type": kind}
        if minmax:
            acc["min"], acc["max"] = minmax
        accessors.append(acc)
        return len(accessors) - 1

    for k, m in enumerate(names):
        pos, nor, idx = prims[m]
        flat_p = [float(c) for p in pos for c in p]
        flat_n = [float(c) for n in nor for c in n]
        lo = [min(p[i] for p in pos) for i in range(3)]
        hi = [max(p[i] for p in pos) for i in range(3)]
        a_pos = add(flat_p, "f", len(pos), "VEC3", 5126, 34962, (lo, hi))
        a_nor = add(flat_n, "f", len(nor), "VEC3", 5126, 34962)
        a_idx = add(idx, "I", len(idx), "SCALAR", 5125, 34963)
        primitives.append({"attributes": {"POSITION": a_pos, "NORMAL": a_nor}, "indices": a_idx, "material": k})
    while len(blob) % 4:
        blob.append(0)
    gltf = {
        "asset": {"version": "2.0", "generator": "envmap scripts/two-rooms.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "two rooms"}],
        "meshes": [{"primitives": primitives, "name": "two rooms"}],
        "materials": [
            {"name": m, "pbrMetallicRoughness": {"baseColorFactor": [*MATERIALS[m], 1.0],
                                                  "metallicFactor": 0.0, "roughnessFactor": 0.8}}
            for m in names
        ],
        "buffers": [{"byteLength": len(blob)}],
        "bufferViews": views,
        "accessors": accessors,
    }
    text = json.dumps(gltf, separators=(",", ":")).encode()
    while len(text) % 4:
        text += b" "
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def main():
    data = build()
    with open(OUT, "wb") as f:
        f.write(data)
    print(f"wrote {OUT} ({len(data)} bytes)", file=sys.stderr)


if __name__ == "__main__":
    main()
