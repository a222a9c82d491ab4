"""The Open3D-compatible RaycastingScene and the closest-point queries,
against numpy brute forces; Open3D itself, where installed, as the oracle
of compute_distance and compute_closest_points."""
import numpy as np
import pytest

import rtaccel
from test_rtaccel import brute_force, rays_at, sphere_mesh


def closest_brute_force(vertices, triangles, points):
    """Distance from each point to the nearest triangle: the nearest of the
    plane projection (when inside the triangle) and the three edges."""
    a, b, c = (vertices[triangles[:, k]].astype(np.float64) for k in range(3))
    best = np.full(len(points), np.inf)
    for i, p in enumerate(points.astype(np.float64)):
        n = np.cross(b - a, c - a)
        q = p - n * (np.einsum("ij,ij->i", p - a, n) / np.einsum("ij,ij->i", n, n))[:, None]
        inside = ((np.einsum("ij,ij->i", np.cross(b - a, q - a), n) >= 0)
                  & (np.einsum("ij,ij->i", np.cross(c - b, q - b), n) >= 0)
                  & (np.einsum("ij,ij->i", np.cross(a - c, q - c), n) >= 0))
        d = np.where(inside, np.linalg.norm(p - q, axis=1), np.inf)
        for s, e in ((a, b), (b, c), (c, a)):
            t = np.clip(np.einsum("ij,ij->i", p - s, e - s) / np.einsum("ij,ij->i", e - s, e - s), 0, 1)
            d = np.minimum(d, np.linalg.norm(p - (s + (e - s) * t[:, None]), axis=1))
        best[i] = d.min()
    return best


def two_geometry_scene():
    sphere = sphere_mesh()
    scene = rtaccel.RaycastingScene()
    first = scene.add_triangles(sphere.vertices, sphere.triangles)
    shifted = sphere.vertices + np.array([3, 0, 0], dtype=np.float32)
    second = scene.add_triangles(shifted, sphere.triangles)
    return scene, sphere, shifted, (first, second)


def test_cast_rays_names_the_geometry_and_its_triangle():
    scene, sphere, shifted, ids = two_geometry_scene()
    assert ids == (0, 1)
    rays = np.concatenate([rays_at(sphere, 100, 5), rays_at(sphere, 100, 6) + np.array([3, 0, 0, 0, 0, 0],
                                                                                         dtype=np.float32)])
    answer = scene.cast_rays(rays.reshape(10, 20, 6))
    assert answer["t_hit"].shape == (10, 20) and answer["primitive_uvs"].shape == (10, 20, 2)
    assert answer["primitive_normals"].shape == (10, 20, 3) and answer["geometry_ids"].dtype == np.uint32
    t = answer["t_hit"].reshape(-1)
    geometry = answer["geometry_ids"].reshape(-1)
    prim = answer["primitive_ids"].reshape(-1)
    # The brute force over both geometries together.
    vertices = np.concatenate([sphere.vertices, shifted])
    triangles = np.concatenate([sphere.triangles, sphere.triangles + len(sphere.vertices)])
    want_t, want_prim, _ = brute_force(vertices, triangles, rays)
    hit = np.isfinite(want_t)
    assert np.array_equal(np.isfinite(t), hit)
    np.testing.assert_allclose(t[hit], want_t[hit], rtol=1e-4)
    count = len(sphere.triangles)
    assert np.array_equal(geometry[hit], (want_prim[hit] >= count).astype(np.uint32))
    assert np.all(prim[hit] < count)
    assert np.all(geometry[~hit] == scene.INVALID_ID) and np.all(prim[~hit] == scene.INVALID_ID)
    normals = answer["primitive_normals"].reshape(-1, 3)
    np.testing.assert_allclose(np.linalg.norm(normals[hit], axis=1), 1, rtol=1e-5)
    assert np.all(normals[~hit] == 0)
    # A normal faces against a ray that enters a closed outward mesh... or along it: either way it is
    # the triangle's own, perpendicular to two of its edges.
    tri = sphere.triangles[prim[hit]]
    base = np.where(geometry[hit, None] == 0, sphere.vertices[tri[:, 0]], shifted[tri[:, 0]])
    edge = np.where(geometry[hit, None] == 0, sphere.vertices[tri[:, 1]], shifted[tri[:, 1]]) - base
    assert np.all(np.abs(np.einsum("ij,ij->i", normals[hit], edge)) < 1e-4)


def test_occlusions_respect_tnear_and_tfar():
    scene, _, _, _ = two_geometry_scene()
    ray = np.array([[0, 0, -3, 0, 0, 1]], dtype=np.float32)  # the unit sphere from t = 2 to 4
    assert scene.test_occlusions(ray)[0]
    assert not scene.test_occlusions(ray, tfar=1.9)[0]
    assert scene.test_occlusions(ray, tnear=2.5)[0]
    assert not scene.test_occlusions(ray, tnear=4.5)[0]
    assert scene.test_occlusions(ray.reshape(1, 1, 6)).shape == (1, 1)


def test_closest_points_and_distances_match_a_brute_force():
    scene, sphere, shifted, _ = two_geometry_scene()
    rng = np.random.default_rng(8)
    points = rng.uniform([-2, -2, -2], [5, 2, 2], size=(300, 3)).astype(np.float32)
    vertices = np.concatenate([sphere.vertices, shifted])
    triangles = np.concatenate([sphere.triangles, sphere.triangles + len(sphere.vertices)])
    want = closest_brute_force(vertices, triangles, points)
    distance = scene.compute_distance(points)
    np.testing.assert_allclose(distance, want, rtol=1e-5, atol=1e-6)
    closest = scene.compute_closest_points(points.reshape(30, 10, 3))
    assert closest["points"].shape == (30, 10, 3) and closest["primitive_ids"].shape == (30, 10)
    on = closest["points"].reshape(-1, 3)
    np.testing.assert_allclose(np.linalg.norm(on - points, axis=1), want, rtol=1e-5, atol=1e-6)
    geometry = closest["geometry_ids"].reshape(-1)
    near_first = closest_brute_force(sphere.vertices, sphere.triangles, points)
    near_second = closest_brute_force(shifted, sphere.triangles, points)
    clear = np.abs(near_first - near_second) > 1e-4
    assert np.array_equal(geometry[clear], (near_second < near_first)[clear].astype(np.uint32))
    # The low-level query: the same answers, and misses for non-finite points.
    low = rtaccel.ClosestPoints(rtaccel.Mesh(vertices, triangles)).query(
        np.vstack([points, [[np.nan, 0, 0]]]))
    np.testing.assert_allclose(low["distance"][:-1], want, rtol=1e-5, atol=1e-6)
    assert low["prim"][-1] == rtaccel.MISS and np.isinf(low["distance"][-1])


def test_pinhole_rays():
    rays = rtaccel.RaycastingScene.create_rays_pinhole(fov_deg=90, center=[0, 0, 0], eye=[0, 0, -5], up=[0, 1, 0],
                                                      width_px=64, height_px=48)
    assert rays.shape == (48, 64, 6) and rays.dtype == np.float32
    assert np.all(rays[..., 0:3] == np.array([0, 0, -5], dtype=np.float32))
    # Directions of unit depth along the view axis (+z here); the middle of the image looks at the centre.
    np.testing.assert_allclose(rays[..., 5], 1, rtol=1e-6)
    middle = (rays[23, 31, 3:6] + rays[24, 32, 3:6]) / 2
    np.testing.assert_allclose(middle[0:2], 0, atol=1e-6)
    # 90 degrees across: the outer pixel centres at (32 - 0.5) / 32 of the half width.
    np.testing.assert_allclose(abs(rays[0, 0, 3]), 31.5 / 32, rtol=1e-5)
    assert rays[0, 0, 3] * rays[0, -1, 3] < 0 and rays[0, 0, 4] * rays[-1, 0, 4] < 0
    # The matrix form with the same camera: the same rays.
    focal = 32.0
    intrinsic = np.array([[focal, 0, 32], [0, focal, 24], [0, 0, 1]])
    extrinsic = np.eye(4)
    # Open3D's camera axes: x = up x forward, y = forward x x, z = forward; here the identity.
    extrinsic[:3, 3] = -extrinsic[:3, :3] @ np.array([0, 0, -5])
    again = rtaccel.RaycastingScene.create_rays_pinhole(intrinsic, extrinsic, 64, 48)
    np.testing.assert_allclose(again, rays, atol=1e-6)
    # Through the scene: the unit sphere fills the middle of the picture.
    scene = rtaccel.RaycastingScene()
    sphere = sphere_mesh()
    scene.add_triangles(sphere.vertices, sphere.triangles)
    t = scene.cast_rays(rays)["t_hit"]
    assert np.isfinite(t[24, 32]) and not np.isfinite(t[0, 0])


def test_bad_input():
    scene = rtaccel.RaycastingScene()
    with pytest.raises(ValueError, match=r"rays must have shape \(\.\.\., 6\)"):
        scene.cast_rays(np.zeros((4, 3), dtype=np.float32))
    with pytest.raises(ValueError, match="triangles must be an integer array"):
        scene.add_triangles(np.zeros((3, 3), np.float32), np.zeros((1, 3), np.float32))
    with pytest.raises(ValueError):
        scene.add_triangles("not a mesh")
    with pytest.raises(ValueError, match="fov_deg"):
        rtaccel.RaycastingScene.create_rays_pinhole(0, [0, 0, 0], [0, 0, 1], [0, 1, 0], 4, 4)
    # An empty scene: every ray misses, every point is infinitely far.
    answer = scene.cast_rays(np.array([[0, 0, 0, 0, 0, 1]], dtype=np.float32))
    assert np.isinf(answer["t_hit"][0]) and answer["geometry_ids"][0] == scene.INVALID_ID
    assert np.isinf(scene.compute_distance(np.zeros((1, 3), np.float32))[0])


def test_against_open3d_closest_points():
    o3d = pytest.importorskip("open3d", reason="python3-open3d is not installed (optional oracle)")
    sphere = sphere_mesh()
    theirs = o3d.t.geometry.RaycastingScene()
    theirs.add_triangles(o3d.core.Tensor(sphere.vertices), o3d.core.Tensor(sphere.triangles))
    ours = rtaccel.RaycastingScene()
    ours.add_triangles(sphere.vertices, sphere.triangles)
    points = np.random.default_rng(9).uniform(-2, 2, size=(2000, 3)).astype(np.float32)
    np.testing.assert_allclose(ours.compute_distance(points),
                               theirs.compute_distance(o3d.core.Tensor(points)).numpy(), atol=1e-5)
    mine = ours.compute_closest_points(points)
    other = theirs.compute_closest_points(o3d.core.Tensor(points))
    # The same point (on an edge or a corner, any triangle sharing it may be named), except where two
    # points of the surface are equally near (query points on the medial surface): another point at the
    # same distance.
    same = np.all(np.abs(mine["points"] - other["points"].numpy()) <= 1e-5, axis=1)
    assert same.mean() > 0.99
    np.testing.assert_allclose(np.linalg.norm(mine["points"] - points, axis=1),
                               np.linalg.norm(other["points"].numpy() - points, axis=1), atol=1e-5)
