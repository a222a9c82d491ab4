"""rtaccel.Scene: many meshes and instances against the same rays through
each mesh's own naive structure (moved into world space by numpy), masks,
moved vertices, disabled geometry, and bad input."""
import threading

import numpy as np
import pytest

import rtaccel

MISS = rtaccel.MISS


def moved(mesh, transform):
    """The mesh with its vertices through a 3x4 transform, in float64."""
    vertices = mesh.vertices.astype(np.float64)
    world = vertices @ transform[:, :3].T + transform[:, 3]
    return rtaccel.Mesh(world.astype(np.float32), mesh.triangles)


def rays_through(box_min, box_max, count, seed):
    """Rays from a sphere around the box toward points inside it."""
    rng = np.random.default_rng(seed)
    centre = (np.asarray(box_min) + box_max) / 2
    radius = np.linalg.norm(np.asarray(box_max) - box_min)
    origins = rng.normal(size=(count, 3))
    origins = centre + radius * origins / np.linalg.norm(origins, axis=1, keepdims=True)
    targets = rng.uniform(box_min, box_max, size=(count, 3))
    return np.hstack([origins, targets - origins]).astype(np.float32)


def nearest_of(answers):
    """Per ray, which of several (t, prim) answers is nearest: (t, index)."""
    ts = np.stack([a["t"] for a in answers])
    return ts.min(axis=0), ts.argmin(axis=0)


ROTATE_AND_SHIFT = np.array([[0, -1, 0, 4], [1, 0, 0, 0], [0, 0, 1, 1]], dtype=np.float64)
SCALE_TWO = np.array([[2, 0, 0, -5], [0, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]], dtype=np.float64)


@pytest.fixture(scope="module")
def meshes():
    sphere = rtaccel.Mesh.load("sphere:2")
    cluster = rtaccel.Mesh.load("clustered:1500:2")
    return sphere, cluster


def test_meshes_and_instances_answer_as_each_mesh_alone(meshes):
    sphere, cluster = meshes
    objects = rtaccel.Scene()
    sphere_id = objects.add_mesh(sphere)
    cluster_id = objects.add_mesh(cluster)
    objects.commit()
    world = rtaccel.Scene()
    own_id = world.add_mesh(moved(sphere, np.array([[1, 0, 0, 0], [0, 1, 0, -4], [0, 0, 1, 0]], dtype=float)))
    world.add_instance(objects, ROTATE_AND_SHIFT, id=7)
    world.add_instance(objects, SCALE_TWO, id=9)
    world.commit()
    box = world.bounds
    rays = rays_through(box[0], box[1], 3000, 3)
    got = world.intersect(rays)

    # The same world as separate meshes, each moved by numpy, traced by naive.
    parts = [(own_id, MISS, moved(sphere, np.array([[1, 0, 0, 0], [0, 1, 0, -4], [0, 0, 1, 0]], dtype=float)))]
    for inst, transform in ((7, ROTATE_AND_SHIFT), (9, SCALE_TWO[:3])):
        parts += [(sphere_id, inst, moved(sphere, transform)), (cluster_id, inst, moved(cluster, transform))]
    answers = [rtaccel.Accelerator(mesh, accel="naive").intersect(rays) for _, _, mesh in parts]
    want_t, which = nearest_of(answers)
    hit = np.isfinite(want_t)
    assert hit.sum() > 800 and (~hit).sum() > 800
    # Hit or miss alike but for rays within rounding of a silhouette.
    assert np.mean(np.isfinite(got["t"]) == hit) > 0.998
    both = hit & np.isfinite(got["t"])
    np.testing.assert_allclose(got["t"][both], want_t[both], rtol=2e-4)
    # Where the nearest part is clear of the second nearest, the same part and triangle.
    ts = np.sort(np.stack([a["t"] for a in answers]), axis=0)
    with np.errstate(invalid="ignore"):
        clear = both & (ts[1] - ts[0] > 1e-3 * np.maximum(ts[0], 1))
    assert clear.sum() > 700
    want_geom = np.array([p[0] for p in parts], dtype=np.uint32)[which]
    want_inst = np.array([p[1] for p in parts], dtype=np.uint32)[which]
    want_prim = np.stack([a["prim"] for a in answers])[which, np.arange(len(rays))]
    assert np.array_equal(got["geom"][clear], want_geom[clear])
    assert np.array_equal(got["inst"][clear], want_inst[clear])
    assert np.array_equal(got["prim"][clear], want_prim[clear])
    assert np.all(got["prim"][~np.isfinite(got["t"])] == MISS)
    # Any hit agrees with the closest hit.
    assert np.array_equal(world.occluded(rays), np.isfinite(got["t"]))
    stats = world.stats()
    assert stats["meshes"] == 1 and stats["instances"] == 2
    assert stats["instanced_triangles"] == 2 * (sphere.triangle_count + cluster.triangle_count)


def test_masks_let_rays_pass_through_geometry(meshes):
    sphere, _ = meshes
    objects = rtaccel.Scene()
    objects.add_mesh(sphere)
    objects.commit()
    world = rtaccel.Scene()
    world.add_instance(objects, np.eye(4), mask=0b10, id=1)
    own = world.add_mesh(moved(sphere, np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 6]], dtype=float)))
    world.set_mask(own, 0b01)
    world.commit()
    # Along +z through both spheres: the instance at z = 0, the own mesh at z = 6.
    rays = np.array([[0.1, 0.2, -5, 0, 0, 1]] * 3, dtype=np.float32)
    got = world.intersect(rays, masks=np.array([0b11, 0b01, 0b100], dtype=np.uint32))
    assert got["inst"][0] == 1 and got["geom"][0] == 0
    assert got["inst"][1] == MISS and got["geom"][1] == own
    assert got["prim"][2] == MISS
    assert list(world.occluded(rays, masks=[0b10, 0b01, 0b100])) == [True, True, False]


def test_moved_vertices_are_refitted_at_commit_and_answer_as_a_fresh_build(meshes):
    sphere, _ = meshes
    scene = rtaccel.Scene(rebuild="always_refit")
    mesh_id = scene.add_mesh(sphere)
    scene.commit()
    rng = np.random.default_rng(5)
    wobbled = sphere.vertices * (1 + 0.1 * rng.standard_normal((len(sphere.vertices), 1))).astype(np.float32)
    scene.update_vertices(mesh_id, wobbled)
    rays = rays_through([-1.3] * 3, [1.3] * 3, 2000, 6)
    before = scene.intersect(rays)  # the last commit still answers
    np.testing.assert_array_equal(before["t"], rtaccel.Accelerator(sphere, accel="naive").intersect(rays)["t"])
    scene.commit()
    assert scene.stats()["refits"] == 1
    assert scene.mesh_stats(mesh_id)["refits"] == 1
    got = scene.intersect(rays)
    want = rtaccel.Accelerator(rtaccel.Mesh(wobbled, sphere.triangles), accel="naive").intersect(rays)
    np.testing.assert_array_equal(got["t"], want["t"])
    np.testing.assert_array_equal(got["prim"], want["prim"])


def test_disabled_and_removed_geometry_is_not_hit(meshes):
    sphere, _ = meshes
    scene = rtaccel.Scene()
    first = scene.add_mesh(sphere)
    second = scene.add_mesh(moved(sphere, np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 6]], dtype=float)))
    scene.commit()
    ray = np.array([[0.1, 0.2, -5, 0, 0, 1]], dtype=np.float32)
    assert scene.intersect(ray)["geom"][0] == first
    scene.disable(first)
    scene.commit()
    assert scene.intersect(ray)["geom"][0] == second
    scene.enable(first)
    scene.remove(second)
    scene.commit()
    assert scene.intersect(ray)["geom"][0] == first
    scene.disable(first)
    scene.commit()
    assert scene.intersect(ray)["prim"][0] == MISS


def test_bad_input_raises_and_keeps_the_last_commit(meshes):
    sphere, _ = meshes
    scene = rtaccel.Scene()
    with pytest.raises(ValueError, match="commit"):
        scene.intersect(np.zeros((1, 6), dtype=np.float32))
    mesh_id = scene.add_mesh(sphere)
    scene.commit()
    ray = np.array([[0.1, 0.2, -5, 0, 0, 1]], dtype=np.float32)
    want = scene.intersect(ray)["t"][0]
    with pytest.raises(ValueError):
        scene.update_vertices(mesh_id, sphere.vertices[:-1])
    with pytest.raises(ValueError):
        scene.update_vertices(99, sphere.vertices)
    with pytest.raises(ValueError, match="shape"):
        scene.add_instance(scene, np.eye(3))
    with pytest.raises(ValueError, match="affine"):
        scene.add_instance(scene, np.ones((4, 4)))
    objects = rtaccel.Scene()
    objects.add_mesh(sphere)
    objects.commit()
    nan = np.eye(4)
    nan[0, 3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        scene.add_instance(objects, nan)
    singular = np.zeros((3, 4))
    with pytest.raises(ValueError, match="singular"):
        scene.add_instance(objects, singular)
    with pytest.raises(ValueError, match="mask"):
        scene.set_mask(mesh_id, -1)
    with pytest.raises(ValueError, match="masks"):
        scene.intersect(ray, masks=np.array([1, 2]))
    with pytest.raises(ValueError, match="masks"):
        scene.intersect(ray, masks=np.array([1.5]))
    with pytest.raises(ValueError, match="rebuild"):
        rtaccel.Scene(rebuild="sometimes")
    with pytest.raises(ValueError):
        rtaccel.Scene(accel="octree")
    scene.commit()
    assert scene.intersect(ray)["t"][0] == want


def test_queries_from_threads_beside_commits(meshes):
    sphere, cluster = meshes
    objects = rtaccel.Scene()
    objects.add_mesh(sphere)
    objects.commit()
    world = rtaccel.Scene()
    instance = world.add_instance(objects, ROTATE_AND_SHIFT, id=3)
    world.add_mesh(cluster)
    world.commit()
    rays = rays_through([-3, -3, -3], [6, 6, 6], 4000, 8)
    want = world.intersect(rays)
    failures = []

    def trace():
        for _ in range(20):
            got = world.intersect(rays)
            if not np.array_equal(got["t"], want["t"]):
                failures.append("answers changed")

    def move():
        for _ in range(20):
            world.set_transform(instance, ROTATE_AND_SHIFT)  # the same place: answers stay
            world.commit()

    threads = [threading.Thread(target=trace) for _ in range(2)] + [threading.Thread(target=move)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not failures
