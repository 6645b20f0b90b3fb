#!/usr/bin/env python3
"""Writes crates/nullspace/tests/data/view3d/panda_primitives.urdf: examples/urdf/panda.urdf
with every <visual> mesh replaced by one primitive fitted to the bounding box of the link's
collision STL from example-robot-data (a sphere when the three sides are alike, a cylinder
along the longest side when the two others are alike, a box otherwise), so that the 3-D view
can be tested without mesh files. The kinematics and inertias are untouched.

usage: /work/venv-pin/bin/python scripts/panda-primitives.py [ROBOTS_DIR]
"""
import re
import struct
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
ROBOTS = Path(sys.argv[1] if len(sys.argv) > 1 else
              "/work/venv-pin/lib/python3.11/site-packages/cmeel.prefix/share/example-robot-data/robots")


def stl_vertices(path):
    b = path.read_bytes()
    n = struct.unpack("<I", b[80:84])[0]
    assert len(b) == 84 + 50 * n, path
    rec = np.frombuffer(b[84:], dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]))
    return rec["v"].reshape(-1, 3).astype(float)


def primitive(v):
    lo, hi = v.min(0), v.max(0)
    size, mid = hi - lo, (hi + lo) / 2
    order = np.argsort(size)
    a, b, c = size[order]
    xyz = " ".join(f"{x:.4f}" for x in mid)
    if c < 1.3 * a:
        return f'<origin xyz="{xyz}" rpy="0 0 0"/><geometry><sphere radius="{c / 2:.4f}"/></geometry>'
    if b < 1.3 * a:
        axis = order[2]
        rpy = {0: "0 1.5707963 0", 1: "1.5707963 0 0", 2: "0 0 0"}[axis]
        return (f'<origin xyz="{xyz}" rpy="{rpy}"/><geometry><cylinder radius="{(a + b) / 4:.4f}" '
                f'length="{c:.4f}"/></geometry>')
    s = " ".join(f"{x:.4f}" for x in size)
    return f'<origin xyz="{xyz}" rpy="0 0 0"/><geometry><box size="{s}"/></geometry>'


def main():
    text = (ROOT / "examples/urdf/panda.urdf").read_text()
    coll = ROBOTS / "panda_description/meshes/collision"

    def visual(m):
        name = re.search(r'meshes/visual/(\w+)\.dae', m.group(0)).group(1)
        return f"<visual>{primitive(stl_vertices(coll / (name + '.stl')))}</visual>"

    out = re.sub(r"<visual>.*?</visual>", visual, text, flags=re.S)
    out = re.sub(r"\s*<collision>.*?</collision>", "", out, flags=re.S)
    dest = ROOT / "crates/nullspace/tests/data/view3d/panda_primitives.urdf"
    dest.parent.mkdir(parents=True, exist_ok=True)
    note = ("<!-- written by scripts/panda-primitives.py from examples/urdf/panda.urdf: "
            "visuals fitted to example-robot-data's collision STLs -->\n")
    head, sep, rest = out.partition("?>\n")
    dest.write_text(head + sep + note + rest if sep else note + out)
    print(dest, out.count("<box"), "boxes", out.count("<cylinder"), "cylinders", out.count("<sphere"), "spheres")


main()
