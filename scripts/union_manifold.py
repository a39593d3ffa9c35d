#!/usr/bin/env python3
"""Peer for the self-union: manifold3d's union of separate closed shells.

    union_manifold.py A.stl B.stl [...] [--repeat N]

Each binary STL is one closed shell (welded here by exact position). Prints one JSON line:
{"volume": ..., "triangles": ..., "seconds": ...} where seconds is the best of N runs of the
boolean alone (mesh construction excluded, as for our timings of the union step).
"""
import json
import sys
import time

import numpy as np
import manifold3d as m3d


def read_stl(path):
    data = open(path, "rb").read()
    n = int.from_bytes(data[80:84], "little")
    rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]), count=n, offset=84)
    corners = rec["v"].reshape(-1, 3)
    verts, inv = np.unique(corners, axis=0, return_inverse=True)
    return verts.astype(np.float32), inv.reshape(-1, 3).astype(np.uint32)


def volume(m):
    return m.volume() if hasattr(m, "volume") else m.get_volume()


def main():
    args = sys.argv[1:]
    repeat = 1
    if "--repeat" in args:
        i = args.index("--repeat")
        repeat = int(args[i + 1])
        del args[i : i + 2]
    shells = []
    for p in args:
        v, t = read_stl(p)
        shells.append(m3d.Manifold(m3d.Mesh(vert_properties=v, tri_verts=t)))
    best = float("inf")
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = m3d.Manifold.batch_boolean(shells, m3d.OpType.Add) if hasattr(m3d.Manifold, "batch_boolean") else sum(shells[1:], shells[0])
        tri = out.num_tri()  # forces evaluation
        best = min(best, time.perf_counter() - t0)
    print(json.dumps({"volume": volume(out), "triangles": tri, "seconds": best}))


if __name__ == "__main__":
    main()
