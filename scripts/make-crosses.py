#!/usr/bin/env python3
"""Cube-map crosses made outside envmap, for the loader's test (crates/envmap-core/tests/loaders.rs).

The six Creek faces (tests/data/cubemaps/Creek, posx.jpg ... negz.jpg) are box-filtered to
64 x 64 and written as PNGs to tests/data/cubemaps/cross-check/faces/, then laid out as a
horizontal cross (4 x 3 faces) and a vertical cross (3 x 4 faces) beside them. The test loads
the crosses with envmap's loader and holds them to the faces, texel for texel: a mistake in
envmap's layout table cannot be made here too, since this table is written from the Vulkan
specification's face table, not from envmap's code.

The face table (Vulkan 1.3 specification, section 16.5.4 "Cube Map Face Selection and
Transformations", table "Cube map face selection and transformations"; WebGPU follows it):
for a direction (rx, ry, rz) whose major axis is

    +X: sc = -rz, tc = -ry        -X: sc = +rz, tc = -ry
    +Y: sc = +rx, tc = +rz        -Y: sc = +rx, tc = -rz
    +Z: sc = +rx, tc = -ry        -Z: sc = -rx, tc = -ry

and s = (sc / |ma| + 1) / 2, t = (tc / |ma| + 1) / 2, with s to the right and t down each
face's image. The crosses unfold the cube around +Z so that neighbouring faces share their
edges; the script checks that against the table below before it writes anything:

    horizontal:      +Y              vertical:     +Y
                 -X  +Z  +X  -Z               -X  +Z  +X
                     -Y                           -Y
                                                  -Z (turned a half turn)

Run from the repository root: python3 scripts/make-crosses.py (needs Pillow).
"""

import os
import sys

from PIL import Image

SIZE = 64
SRC = "tests/data/cubemaps/Creek"
OUT = "tests/data/cubemaps/cross-check"
FACES = ["posx", "negx", "posy", "negy", "posz", "negz"]

# (face, s, t) -> direction, from the table above: the inverse of its face selection.
def direction(face, s, t):
    sc, tc = 2.0 * s - 1.0, 2.0 * t - 1.0
    return {
        "posx": (1.0, -tc, -sc),
        "negx": (-1.0, -tc, sc),
        "posy": (sc, 1.0, tc),
        "negy": (sc, -1.0, -tc),
        "posz": (sc, -tc, 1.0),
        "negz": (-sc, -tc, -1.0),
    }[face]


# Each cross: a grid of cells, each a face and its turn (0 or 180 degrees).
HORIZONTAL = {(1, 0): ("posy", 0), (0, 1): ("negx", 0), (1, 1): ("posz", 0), (2, 1): ("posx", 0),
              (3, 1): ("negz", 0), (1, 2): ("negy", 0)}
VERTICAL = {(1, 0): ("posy", 0), (0, 1): ("negx", 0), (1, 1): ("posz", 0), (2, 1): ("posx", 0),
            (1, 2): ("negy", 0), (1, 3): ("negz", 180)}


def cell_direction(cell, turn, u, v):
    """The direction at (u, v) in [0, 1]^2 of a cell whose face image is turned by `turn`."""
    face = cell
    if turn == 180:
        u, v = 1.0 - u, 1.0 - v
    return direction(face, u, v)


def check_edges(layout, name):
    """Neighbouring cells must show the same directions along their shared edge."""
    for (cx, cy), (face, turn) in layout.items():
        for (dx, dy) in [(1, 0), (0, 1)]:
            other = layout.get((cx + dx, cy + dy))
            if other is None:
                continue
            for k in range(9):
                a = (k + 0.5) / 9.0
                # The right edge of this cell against the left edge of the next, or the
                # bottom edge against the top edge.
                p = cell_direction(face, turn, 1.0, a) if dx else cell_direction(face, turn, a, 1.0)
                q = cell_direction(other[0], other[1], 0.0, a) if dx else cell_direction(other[0], other[1], a, 0.0)
                if any(abs(x - y) > 1e-9 for x, y in zip(p, q)):
                    sys.exit(f"{name}: {face} and {other[0]} do not meet along their edge: {p} vs {q}")


def main():
    check_edges(HORIZONTAL, "horizontal cross")
    check_edges(VERTICAL, "vertical cross")
    os.makedirs(os.path.join(OUT, "faces"), exist_ok=True)
    faces = {}
    for f in FACES:
        img = Image.open(os.path.join(SRC, f + ".jpg")).convert("RGB")
        faces[f] = img.resize((SIZE, SIZE), Image.Resampling.BOX)
        faces[f].save(os.path.join(OUT, "faces", f + ".png"))
    for layout, name, (w, h) in [(HORIZONTAL, "horizontal-cross", (4, 3)), (VERTICAL, "vertical-cross", (3, 4))]:
        cross = Image.new("RGB", (w * SIZE, h * SIZE), (0, 0, 0))
        for (cx, cy), (face, turn) in layout.items():
            img = faces[face].rotate(180) if turn == 180 else faces[face]
            cross.paste(img, (cx * SIZE, cy * SIZE))
        cross.save(os.path.join(OUT, name + ".png"))
    print(f"wrote {OUT}/faces/*.png, horizontal-cross.png and vertical-cross.png")


if __name__ == "__main__":
    main()
