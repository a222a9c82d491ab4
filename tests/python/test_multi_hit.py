"""Every crossing once: AllHits, RaycastingScene's count_intersections,
compute_occupancy and compute_signed_distance, and the trimesh-style
RayMeshIntersector, against closed-form answers (a cube's shared edges and
corners, a convex mesh's inside test) and the closest-hit query."""
import numpy as np
import pytest

import rtaccel
from test_rtaccel import rays_at, sphere_mesh

CUBE_VERTICES = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=np.float32)
# Two triangles per face, outward, each face cut along one of its diagonals.
CUBE_FACES = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                       [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])


def in_cube(points):
    return np.all((points > 0) & (points < 1), axis=1)


def test_rays_through_shared_edges_and_corners_cross_a_cube_twice():
    hits = rtaccel.AllHits(rtaccel.Mesh(CUBE_VERTICES, CUBE_FACES))
    rays = np.array([
        [0.25, 0.25, -1, 0, 0, 1],   # both z faces on their diagonal
        [0.75, 0.25, -1, 0, 0, 1],   # the other diagonal
        [0.5, -1, -1, 0, 1, 1],      # in through the edge y = z = 0, out through y = z = 1
        [-1, -1, -1, 1, 1, 1],       # corner to corner
        [-1, 2, -1, 1, -1, 1],
        [0.3, 0.6, -1, 0, 0, 1],     # face interiors
    ], dtype=np.float32)
    assert list(hits.count(rays)) == [2] * len(rays)
    found = hits.hits(rays)
    assert list(np.bincount(found["ray"], minlength=len(rays))) == [2] * len(rays)
    # Ray by ray, nearest first.
    for r in range(len(rays)):
        t = found["t"][found["ray"] == r]
        assert t[0] < t[1]


def test_count_occupancy_and_signed_distance():
    scene = rtaccel.RaycastingScene()
    scene.add_triangles(CUBE_VERTICES, CUBE_FACES.astype(np.uint32))
    rng = np.random.default_rng(12)
    points = rng.uniform(-0.5, 1.5, size=(3000, 3)).astype(np.float32)
    # Points on the cube's diagonal planes and mid-planes too: their rays along +x+y+z meet edges.
    points[:200, 1] = points[:200, 0]
    points[200:400, 2] = 0.5
    inside = in_cube(points)
    assert 0.05 < inside.mean() < 0.5
    occupancy = scene.compute_occupancy(points)
    assert occupancy.dtype == np.float32
    assert np.array_equal(occupancy == 1, inside)
    signed = scene.compute_signed_distance(points)
    distance = scene.compute_distance(points)
    np.testing.assert_array_equal(np.abs(signed), distance)
    assert np.array_equal(signed < 0, inside)
    # The centre: inside, 0.5 from every face.
    assert scene.compute_signed_distance(np.full((1, 3), 0.5, np.float32))[0] == pytest.approx(-0.5)
    # From outside, straight through and straight away.
    counts = scene.count_intersections(np.array([[0.5, 0.5, -3, 0, 0, 1], [0.5, 0.5, -3, 0, 0, -1]],
                                                dtype=np.float32))
    assert counts.dtype == np.int32 and list(counts) == [2, 0]


def test_ray_mesh_intersector():
    sphere = sphere_mesh()
    intersector = rtaccel.RayMeshIntersector(sphere.vertices, sphere.triangles)
    rays = rays_at(sphere, 300, 13)
    origins, directions = rays[:, 0:3], rays[:, 3:6]
    closest = rtaccel.Accelerator(sphere).intersect(rays)
    first = intersector.intersects_first(origins, directions)
    assert np.array_equal(first, np.where(closest["prim"] == rtaccel.MISS, -1, closest["prim"].astype(np.int64)))
    assert np.array_equal(intersector.intersects_any(origins, directions), first >= 0)
    # Every ray that hits the closed sphere crosses it twice: the first is the closest hit.
    locations, index_ray, index_tri = intersector.intersects_location(origins, directions)
    per_ray = np.bincount(index_ray, minlength=len(rays))
    assert np.array_equal(per_ray, np.where(first >= 0, 2, 0))
    firsts = np.searchsorted(index_ray, np.nonzero(first >= 0)[0])
    assert np.array_equal(index_tri[firsts], first[first >= 0])
    hit_at = origins[first >= 0] + closest["t"][first >= 0, None] * directions[first >= 0]
    np.testing.assert_allclose(locations[firsts], hit_at, atol=1e-5)
    # The locations lie on their triangles' planes.
    a = sphere.vertices[sphere.triangles[index_tri, 0]]
    normal = np.cross(sphere.vertices[sphere.triangles[index_tri, 1]] - a,
                      sphere.vertices[sphere.triangles[index_tri, 2]] - a)
    assert np.all(np.abs(np.einsum("ij,ij->i", normal, locations - a)) < 1e-5)
    tri, ray = intersector.intersects_id(origins, directions, max_hits=1)
    assert np.array_equal(np.bincount(ray, minlength=len(rays)), np.where(first >= 0, 1, 0))
    tri_single, ray_single = intersector.intersects_id(origins, directions, multiple_hits=False)
    assert np.array_equal(tri_single, first[first >= 0]) and np.array_equal(tri, tri_single)
    cube = rtaccel.RayMeshIntersector(CUBE_VERTICES, CUBE_FACES)
    points = np.random.default_rng(14).uniform(-0.5, 1.5, size=(1000, 3))
    assert np.array_equal(cube.contains_points(points), in_cube(points))
    with pytest.raises(ValueError, match="ray origins but"):
        intersector.intersects_first(origins[:3], directions[:2])
    with pytest.raises(ValueError, match=r"ray_origins must have shape \(n, 3\)"):
        intersector.intersects_any(np.zeros((2, 2)), np.zeros((2, 2)))
