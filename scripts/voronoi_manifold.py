#!/usr/bin/env python3
"""Peer for the Voronoi benchmark: cut a closed binary STL into the Voronoi cells of the
given seeds with manifold3d, one boolean per cell (the way Cell Fracture-style tools do it).

Usage: python voronoi_manifold.py MESH.stl SEEDS.txt

Each cell is a box (the mesh's bounding box grown by a tenth) trimmed by the bisector
planes of the other seeds in order of distance, until the next seed is more than twice the
cell's bounding-box radius away (no farther seed can clip it) (Manifold.trim_by_plane on the small convex cell, cheap), then
intersected with the mesh (the per-cell boolean, whose cost grows with the mesh). Phases:
t.read (numpy STL read), t.merge (exact vertex merge), t.build (Manifold from arrays),
t.cells (the convex cells), t.cut (the intersections, forced by num_tri). One JSON line.
Uses the helpers of ../shared/peers/_common.py (found relative to this script).
"""
import json
import os
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "shared", "peers"))
from _common import Timer, merge_exact, read_stl_binary, signed_volume  # noqa: E402

import numpy as np  # noqa: E402
from importlib.metadata import version  # noqa: E402
from manifold3d import Manifold, Mesh  # noqa: E402


def peak_rss_kib():
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


def main():
    mesh_path, seeds_path = sys.argv[1], sys.argv[2]
    seeds = np.loadtxt(seeds_path, dtype=np.float64).reshape(-1, 3)
    T = Timer()
    with T("read"):
        tri = read_stl_binary(mesh_path)
    with T("merge"):
        verts, faces = merge_exact(tri)
    with T("build"):
        man = Manifold(Mesh(vert_properties=np.ascontiguousarray(verts, dtype=np.float32),
                            tri_verts=np.ascontiguousarray(faces, dtype=np.uint32)))
        man.num_tri()
    lo, hi = verts.min(axis=0), verts.max(axis=0)
    grow = 0.1 * np.linalg.norm(hi - lo) + 1e-3
    lo, hi = lo - grow, hi + grow
    with T("cells"):
        box = Manifold.cube(tuple(float(x) for x in (hi - lo))).translate(tuple(float(x) for x in lo))
        cells = []
        for i, s in enumerate(seeds):
            c = box
            dist = np.sqrt(((seeds - s) ** 2).sum(axis=1))
            for j in np.argsort(dist)[1:]:
                # stop once no farther seed can clip the cell (twice its radius)
                b = c.bounding_box()
                corners = np.array([[x, y, z] for x in (b[0], b[3]) for y in (b[1], b[4])
                                    for z in (b[2], b[5])])
                if dist[j] > 2.0 * np.sqrt(((corners - s) ** 2).sum(axis=1)).max():
                    break
                t = seeds[j]
                n = t - s
                # keep the side nearer to s: n·p <= (|t|² − |s|²)/2, i.e. (−n)·p >= −d
                d = 0.5 * (t @ t - s @ s)
                ln = np.linalg.norm(n)
                c = c.trim_by_plane(tuple(float(x) for x in (-n / ln)), float(-d / ln))
            cells.append(c)
        for c in cells:
            c.num_tri()
    pieces = []
    with T("cut"):
        for c in cells:
            p = man ^ c
            p.num_tri()
            pieces.append(p)
    vol = sum(p.volume() for p in pieces)
    out = {"peer": "manifold3d", "version": version("manifold3d"), "job": "voronoi%d" % len(seeds),
           "mesh": os.path.basename(mesh_path), "tris_in": int(len(faces)),
           "pieces": int(sum(1 for p in pieces if p.num_tri() > 0)),
           "volume_in": float(signed_volume(verts, faces)), "volume_sum": float(vol),
           "t": {k: round(v, 4) for k, v in T.t.items()}, "peak_rss_kib": peak_rss_kib()}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
