"""Casts a grid of camera rays at a mesh and prints what they hit.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/cast_rays.py [MESH]

MESH is a mesh file (OBJ, PLY, OFF, STL, glTF, ...) or a scene spec such as
sphere:3 (the default)."""
import sys

import numpy as np

import rtaccel

mesh = rtaccel.Mesh.load(sys.argv[1] if len(sys.argv) > 1 else "sphere:3")
scene = rtaccel.Accelerator(mesh)  # bvh8, all threads

# A pinhole camera on the +z side of the mesh's box, looking at its centre.
lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
centre, size = (lo + hi) / 2, float((hi - lo).max())
eye = centre + np.array([0, 0, 2 * size], dtype=np.float32)
width, height = 64, 48
x, y = np.meshgrid(np.linspace(-0.5, 0.5, width), np.linspace(0.375, -0.375, height))
targets = centre + size * np.stack([x, y, np.zeros_like(x)], axis=-1).reshape(-1, 3)
rays = np.hstack([np.broadcast_to(eye, targets.shape), targets - eye]).astype(np.float32)

hits = scene.intersect(rays)
hit = hits["prim"] != rtaccel.MISS
print(f"{mesh.triangle_count} triangles, {len(rays)} rays, {hit.sum()} hits")
print(f"nearest hit at t = {hits['t'][hit].min():.3f}" if hit.any() else "no hits")
for row in hit.reshape(height, width)[::4]:
    print("".join("#" if h else "." for h in row[::2]))
print(scene.stats()["accel"], f"{scene.stats()['bytes_per_triangle']:.1f} bytes per triangle")
