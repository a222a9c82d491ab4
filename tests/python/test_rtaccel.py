"""The Python module against a numpy brute force and the library's own naive
structure; bad input raising clear exceptions."""
import math
import os

import numpy as np
import pytest

import rtaccel


def sphere_mesh():
    return rtaccel.Mesh.load("sphere:2")


def brute_force(vertices, triangles, rays):
    """Closest hit of each ray by Moller-Trumbore in float64 over every
    triangle: (t, prim, second-closest t) per ray, t = inf on a miss."""
    v0 = vertices[triangles[:, 0]].astype(np.float64)
    e1 = vertices[triangles[:, 1]].astype(np.float64) - v0
    e2 = vertices[triangles[:, 2]].astype(np.float64) - v0
    out_t = np.full(len(rays), np.inf)
    out_prim = np.full(len(rays), rtaccel.MISS, dtype=np.uint64)
    second = np.full(len(rays), np.inf)
    for i, ray in enumerate(rays.astype(np.float64)):
        org, direction = ray[0:3], ray[3:6]
        p = np.cross(direction, e2)
        det = np.einsum("ij,ij->i", e1, p)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = org - v0
            u = np.einsum("ij,ij->i", s, p) * inv
            q = np.cross(s, e1)
            v = (q @ direction) * inv
            t = np.einsum("ij,ij->i", e2, q) * inv
        hit = (np.abs(det) > 1e-30) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0)
        if hit.any():
            ts = np.where(hit, t, np.inf)
            order = np.argsort(ts)
            out_t[i], out_prim[i] = ts[order[0]], order[0]
            second[i] = ts[order[1]] if len(order) > 1 else np.inf
    return out_t, out_prim, second


def rays_at(mesh, count, seed):
    """Rays from outside the unit sphere's box toward points near the
    origin, half of them aimed to miss."""
    rng = np.random.default_rng(seed)
    origins = rng.normal(size=(count, 3))
    origins *= 3.0 / np.linalg.norm(origins, axis=1, keepdims=True)
    targets = rng.uniform(-1.3, 1.3, size=(count, 3))
    return np.hstack([origins, targets - origins]).astype(np.float32)


def test_closest_hits_match_a_numpy_brute_force():
    mesh = sphere_mesh()
    rays = rays_at(mesh, 300, 1)
    want_t, want_prim, second = brute_force(mesh.vertices, mesh.triangles, rays)
    got = rtaccel.Accelerator(mesh).intersect(rays)
    hit = np.isfinite(want_t)
    assert hit.sum() > 50 and (~hit).sum() > 20
    # Hit or miss alike, except for rays within rounding of a triangle's edge.
    assert np.array_equal(np.isfinite(got["t"]), hit)
    np.testing.assert_allclose(got["t"][hit], want_t[hit], rtol=1e-4)
    with np.errstate(invalid="ignore"):  # inf - inf on the misses
        clear = hit & (second - want_t > 1e-3)
    assert np.array_equal(got["prim"][clear], want_prim[clear])
    assert np.all(got["prim"][~hit] == rtaccel.MISS)
    # uv: the hit point from the weights is the hit point from t.
    tri = mesh.triangles[got["prim"][hit]]
    verts = mesh.vertices
    u, v = got["uv"][hit, 0:1], got["uv"][hit, 1:2]
    from_uv = (1 - u - v) * verts[tri[:, 0]] + u * verts[tri[:, 1]] + v * verts[tri[:, 2]]
    from_t = rays[hit, 0:3] + got["t"][hit, None] * rays[hit, 3:6]
    np.testing.assert_allclose(from_uv, from_t, atol=1e-4)


@pytest.mark.parametrize("accel", [name for name in rtaccel.accelerator_names() if name != "naive"])
def test_every_accelerator_answers_as_naive_bit_for_bit(accel):
    mesh = rtaccel.Mesh.load("clustered:2000:3")
    rays = rays_at(mesh, 500, 2) * 0.5  # the scene is the unit cube
    reference = rtaccel.Accelerator(mesh, accel="naive")
    structure = rtaccel.Accelerator(mesh, accel=accel, threads=2)
    want, got = reference.intersect(rays), structure.intersect(rays)
    for key in ("t", "prim", "uv"):
        assert np.array_equal(got[key], want[key]), key
    assert np.array_equal(structure.occluded(rays), reference.occluded(rays))


def test_tmin_and_tmax_of_eight_column_rays():
    mesh = sphere_mesh()
    ray = np.array([[0, 0, -3, 0, 0, 0, 1, np.inf]], dtype=np.float32)
    accel = rtaccel.Accelerator(mesh)
    t = accel.intersect(ray)["t"][0]
    assert 1.9 < t < 2.1  # the near side of the unit sphere
    short = ray.copy()
    short[0, 7] = t * 0.99
    assert accel.intersect(short)["prim"][0] == rtaccel.MISS
    assert not accel.occluded(short)[0]
    past = ray.copy()
    past[0, 3] = t * 1.01  # tmin past the near side: the far side
    assert 3.9 < accel.intersect(past)["t"][0] < 4.1
    # Six columns, float64, Fortran order: the same answer.
    six = np.asfortranarray(np.array([[0, 0, -3, 0, 0, 1]], dtype=np.float64))
    assert accel.intersect(six)["t"][0] == t


def test_nan_and_empty_inputs():
    mesh = sphere_mesh()
    accel = rtaccel.Accelerator(mesh)
    nan_rays = np.array([[math.nan, 0, 0, 0, 0, 1], [0, 0, -3, 0, 0, 0]], dtype=np.float32)
    hits = accel.intersect(nan_rays)
    assert np.all(hits["prim"] == rtaccel.MISS) and np.all(np.isinf(hits["t"]))
    empty = accel.intersect(np.zeros((0, 6), dtype=np.float32))
    assert empty["t"].shape == (0,) and empty["uv"].shape == (0, 2)
    nothing = rtaccel.Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32))
    assert not rtaccel.Accelerator(nothing).occluded(np.array([[0, 0, -3, 0, 0, 1]], dtype=np.float32))[0]


def test_bad_input_raises_clear_errors():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float32)
    triangles = np.array([[0, 1, 2]], dtype=np.int32)
    with pytest.raises(ValueError, match=r"vertices must have shape \(N, 3\)"):
        rtaccel.Mesh(vertices[:, :2], triangles)
    with pytest.raises(ValueError, match="triangles must be an integer array"):
        rtaccel.Mesh(vertices, triangles.astype(np.float32))
    with pytest.raises(ValueError, match="outside"):
        rtaccel.Mesh(vertices, -triangles)
    mesh = rtaccel.Mesh(vertices, triangles)
    with pytest.raises(ValueError, match="unknown accelerator"):
        rtaccel.Accelerator(mesh, accel="kd-tree")
    with pytest.raises(ValueError, match="triangle_test"):
        rtaccel.Accelerator(mesh, triangle_test="fast")
    accel = rtaccel.Accelerator(mesh)
    with pytest.raises(ValueError, match=r"rays must have shape \(N, 6\)"):
        accel.intersect(np.zeros((4, 7), dtype=np.float32))
    with pytest.raises(ValueError, match="rays must be a real array"):
        accel.intersect(np.zeros((4, 6), dtype=np.int64))
    with pytest.raises(RuntimeError):
        rtaccel.Mesh.load("/nonexistent/mesh.obj")


def test_invalid_triangles_are_skipped_and_counted():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [np.nan, 0, 0]], dtype=np.float32)
    triangles = np.array([[0, 1, 2], [0, 1, 3], [0, 0, 1], [0, 1, 9]])
    mesh = rtaccel.Mesh(vertices, triangles)
    assert mesh.validate() == {"triangles": 4, "valid": 1, "index_out_of_range": 1, "non_finite": 1,
                               "degenerate": 1}
    hits = rtaccel.Accelerator(mesh).intersect(np.array([[0.2, 0.2, -1, 0, 0, 1]], dtype=np.float32))
    assert hits["prim"][0] == 0 and hits["t"][0] == pytest.approx(1.0)


def test_compact_structure_shares_the_mesh():
    mesh = sphere_mesh()
    rays = rays_at(mesh, 200, 3)
    compact = rtaccel.Accelerator(mesh, accel="bvh8-compact")
    assert compact.stats()["mesh_copy_bytes"] == 0
    assert compact.stats()["triangle_bytes"] == 0
    full = rtaccel.Accelerator(mesh)
    assert compact.stats()["total_bytes"] * 2 < full.stats()["total_bytes"]
    assert np.array_equal(compact.intersect(rays)["t"], full.intersect(rays)["t"])


def test_refit_follows_moved_vertices():
    mesh = sphere_mesh()
    moved = rtaccel.Mesh(mesh.vertices + np.float32(0.25), mesh.triangles)
    rays = rays_at(mesh, 200, 4)
    accel = rtaccel.Accelerator(mesh)
    assert accel.can_refit and accel.refit(moved)
    fresh = rtaccel.Accelerator(moved)
    assert np.array_equal(accel.intersect(rays)["prim"], fresh.intersect(rays)["prim"])
    assert not rtaccel.Accelerator(mesh, accel="grid").refit(moved)


def test_stats_describe_the_structure():
    stats = rtaccel.Accelerator(sphere_mesh(), accel="bvh8").stats()
    assert stats["accel"] == "bvh8" and stats["valid_triangles"] == stats["triangles"] > 0
    assert stats["total_bytes"] == stats["node_bytes"] + stats["index_bytes"] + stats["triangle_bytes"]
    assert stats["build_ms"] > 0 and stats["sah_cost"] > 0


@pytest.mark.skipif(not os.path.exists(os.path.join(os.environ.get("RTACCEL_TEST_MESH_DIR", ""), "bunny00.off")),
                    reason="the real meshes are not fetched (scripts/fetch-meshes.sh)")
def test_a_real_mesh_from_a_file():
    mesh = rtaccel.Mesh.load(os.path.join(os.environ["RTACCEL_TEST_MESH_DIR"], "bunny00.off"))
    assert mesh.triangle_count == 75408
    box_min, box_max = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    centre = (box_min + box_max) / 2
    origin = centre + np.array([0, 0, 3 * (box_max - box_min).max()], dtype=np.float32)
    ray = np.hstack([origin, centre - origin])[None, :].astype(np.float32)
    assert rtaccel.Accelerator(mesh).intersect(ray)["prim"][0] != rtaccel.MISS
