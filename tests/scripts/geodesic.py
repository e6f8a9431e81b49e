"""Exact geodesic lengths between vertex pairs of a triangle mesh: the
MMP algorithm (Mitchell, Mount and Papadimitriou, 1987, as Surazhsky et
al. implemented it) through pygeodesic, the globally shortest path over
the surface. (potpourri3d's edge-flip geodesic only straightens the
edge path Dijkstra finds, so round a hill it may stay on the longer
side.)

Usage: geodesic.py MESH PAIRS OUT. MESH holds lines "v x y z" and
"f i j k" (0-based); PAIRS lines "i j" (vertex indices); OUT gets one
length per pair, in order. Written and read by
tests/tests/crawl_geodesic.rs.
"""

import sys

import numpy as np
import pygeodesic.geodesic as geodesic


def main():
    mesh, pairs, out = sys.argv[1:4]
    verts, faces = [], []
    with open(mesh) as f:
        for line in f:
            kind, *rest = line.split()
            if kind == "v":
                verts.append([float(x) for x in rest])
            elif kind == "f":
                faces.append([int(x) for x in rest])
    solver = geodesic.PyGeodesicAlgorithmExact(
        np.array(verts, dtype=np.float64), np.array(faces, dtype=np.int32)
    )
    lengths = []
    with open(pairs) as f:
        for line in f:
            i, j = (int(x) for x in line.split())
            distance, _ = solver.geodesicDistance(i, j)
            lengths.append(float(distance))
    with open(out, "w") as f:
        f.write("".join(f"{x!r}\n" for x in lengths))


if __name__ == "__main__":
    main()
