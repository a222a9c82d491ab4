"""RaycastingScene with the names, argument shapes, dtypes and result
dictionaries of Open3D 0.16's open3d.t.geometry.RaycastingScene, on rtaccel.

Inputs are numpy arrays or anything with a .numpy() method (Open3D tensors);
results are numpy arrays. The geometries of a scene share one structure,
built at the first query after they change (as Embree builds one BVH over a
scene's static triangles); ids follow the order of add_triangles.
count_intersections counts every crossing once, also where a ray passes
through an edge or a corner shared by triangles (rtaccel.AllHits), so the
inside tests of compute_occupancy and compute_signed_distance (the parity
of the crossings of a ray from the point along +x+y+z, as Open3D's) hold
on closed meshes."""
import numpy as np

from ._core import MISS, Accelerator, AllHits, ClosestPoints, Mesh


def _numpy(value, what):
    if hasattr(value, "numpy"):
        value = value.numpy()
    array = np.asarray(value)
    if array.dtype == object:
        raise ValueError(f"{what} must be an array, got {type(value).__name__}")
    return array


def _last_dim(value, what, size):
    array = _numpy(value, what)
    if array.ndim < 1 or array.shape[-1] != size:
        raise ValueError(f"{what} must have shape (..., {size}), got {array.shape}")
    if array.dtype.kind != "f":
        raise ValueError(f"{what} must be a float array, got dtype {array.dtype}")
    return array


class RaycastingScene:
    """A scene of triangle meshes for ray casting and distance queries."""

    INVALID_ID = int(MISS)

    def __init__(self, nthreads=0):
        self._threads = int(nthreads)
        self._geometries = []  # (vertices float32 (N, 3), triangles uint32 (M, 3))
        self._built = None

    def add_triangles(self, vertex_positions, triangle_indices=None):
        """Adds a mesh: vertex positions (N, 3) float32 and triangle indices
        (M, 3) uint32, or an open3d.t.geometry.TriangleMesh. Returns its id."""
        if triangle_indices is None:
            mesh = vertex_positions
            if not hasattr(mesh, "vertex") or not hasattr(mesh, "triangle"):
                raise ValueError("add_triangles takes (vertex_positions, triangle_indices) or a TriangleMesh")
            vertex_positions, triangle_indices = mesh.vertex.positions, mesh.triangle.indices
        vertices = _numpy(vertex_positions, "vertex_positions")
        triangles = _numpy(triangle_indices, "triangle_indices")
        Mesh(vertices, triangles)  # the library's checks: shapes, dtypes, index range
        self._geometries.append((vertices.astype(np.float32), triangles.astype(np.uint32)))
        self._built = None
        return len(self._geometries) - 1

    def _scene(self):
        if self._built is None:
            counts = np.array([len(t) for _, t in self._geometries], dtype=np.int64)
            first_triangle = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
            vertex_offsets = np.concatenate([[0], np.cumsum([len(v) for v, _ in self._geometries])])
            vertices = np.concatenate([v for v, _ in self._geometries] + [np.zeros((0, 3), np.float32)])
            triangles = np.concatenate([t.astype(np.int64) + off for (_, t), off in
                                        zip(self._geometries, vertex_offsets)] + [np.zeros((0, 3), np.int64)])
            mesh = Mesh(vertices, triangles)
            corners = vertices[triangles] if len(triangles) else np.zeros((0, 3, 3), np.float32)
            normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
            with np.errstate(invalid="ignore", divide="ignore"):
                normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
            self._built = {
                "mesh": mesh,
                "first_triangle": first_triangle,
                "geometry_of": np.repeat(np.arange(len(counts), dtype=np.uint32), counts),
                "normals": np.nan_to_num(normals).astype(np.float32),
                "normals_or_zero": np.vstack([np.nan_to_num(normals), np.zeros((1, 3))]).astype(np.float32),
                "rays": Accelerator(mesh, threads=self._threads),
                "points": None,
                "crossings": None,
            }
        return self._built

    def _ids(self, built, prim):
        """(geometry_ids, primitive_ids) of merged triangle indices, INVALID_ID where none."""
        found = prim != MISS
        if len(self._geometries) == 1:
            # One geometry: its triangles are the merged ones, MISS is INVALID_ID.
            return np.where(found, np.uint32(0), np.uint32(self.INVALID_ID)), prim, found
        geometry = np.full(prim.shape, self.INVALID_ID, dtype=np.uint32)
        local = np.full(prim.shape, self.INVALID_ID, dtype=np.uint32)
        geometry[found] = built["geometry_of"][prim[found]]
        local[found] = prim[found] - built["first_triangle"][geometry[found]]
        return geometry, local, found

    def cast_rays(self, rays, nthreads=0):
        """Closest hits of rays (..., 6) (origin, direction): t_hit, geometry_ids,
        primitive_ids, primitive_uvs and primitive_normals."""
        del nthreads  # the scene's thread count is used
        array = _last_dim(rays, "rays", 6)
        shape = array.shape[:-1]
        built = self._scene()
        hits = built["rays"].intersect(array.reshape(-1, 6))
        geometry, local, found = self._ids(built, hits["prim"])
        # Misses read the appended zero normal; their uv is already 0.
        normals = built["normals_or_zero"][np.minimum(hits["prim"], len(built["normals"]))]
        uvs = hits["uv"]
        return {
            "t_hit": hits["t"].reshape(shape),
            "geometry_ids": geometry.reshape(shape),
            "primitive_ids": local.reshape(shape),
            "primitive_uvs": uvs.astype(np.float32).reshape(shape + (2,)),
            "primitive_normals": normals.reshape(shape + (3,)),
        }

    def test_occlusions(self, rays, tnear=0.0, tfar=np.inf, nthreads=0):
        """Whether each ray (..., 6) hits anything with tnear <= t <= tfar."""
        del nthreads
        array = _last_dim(rays, "rays", 6)
        flat = array.reshape(-1, 6).astype(np.float32)
        eight = np.empty((len(flat), 8), dtype=np.float32)
        eight[:, 0:3], eight[:, 4:7] = flat[:, 0:3], flat[:, 3:6]
        eight[:, 3], eight[:, 7] = np.float32(tnear), np.float32(tfar)
        return self._scene()["rays"].occluded(eight).reshape(array.shape[:-1])

    def _crossings(self):
        built = self._scene()
        if built["crossings"] is None:
            built["crossings"] = AllHits(built["mesh"], threads=self._threads)
        return built["crossings"]

    def count_intersections(self, rays, nthreads=0):
        """Crossings of each ray (..., 6) with the surfaces, t >= 0 (int32)."""
        del nthreads
        array = _last_dim(rays, "rays", 6)
        counts = self._crossings().count(array.reshape(-1, 6))
        return counts.astype(np.int32).reshape(array.shape[:-1])

    def _inside(self, query_points):
        array = _last_dim(query_points, "query_points", 3)
        flat = array.reshape(-1, 3).astype(np.float32)
        rays = np.hstack([flat, np.ones_like(flat)])
        return (self._crossings().count(rays) % 2 == 1).reshape(array.shape[:-1])

    def compute_occupancy(self, query_points, nthreads=0, nsamples=1):
        """1.0 for query points (..., 3) inside the (closed) surfaces, else 0.0
        (float32): the parity of a ray's crossings. nsamples, Open3D's vote over
        several ray directions, is not needed: crossings are counted exactly."""
        del nthreads, nsamples
        return self._inside(query_points).astype(np.float32)

    def compute_signed_distance(self, query_points, nthreads=0, nsamples=1):
        """compute_distance, negative inside the (closed) surfaces."""
        del nthreads, nsamples
        distance = self.compute_distance(query_points)
        return np.where(self._inside(query_points), -distance, distance).astype(np.float32)

    def _closest(self, query_points):
        array = _last_dim(query_points, "query_points", 3)
        built = self._scene()
        if built["points"] is None:
            built["points"] = ClosestPoints(built["mesh"], threads=self._threads)
        return array.shape[:-1], built, built["points"].query(array.reshape(-1, 3))

    def compute_closest_points(self, query_points, nthreads=0):
        """Nearest surface points of query points (..., 3): points, geometry_ids,
        primitive_ids, primitive_uvs and primitive_normals."""
        del nthreads
        shape, built, found = self._closest(query_points)
        geometry, local, hit = self._ids(built, found["prim"])
        normals = np.zeros((len(hit), 3), dtype=np.float32)
        normals[hit] = built["normals"][found["prim"][hit]]
        return {
            "points": found["points"].reshape(shape + (3,)),
            "geometry_ids": geometry.reshape(shape),
            "primitive_ids": local.reshape(shape),
            "primitive_uvs": found["uv"].reshape(shape + (2,)),
            "primitive_normals": normals.reshape(shape + (3,)),
        }

    def compute_distance(self, query_points, nthreads=0):
        """Distance from each query point (..., 3) to the surface."""
        del nthreads
        shape, _, found = self._closest(query_points)
        return found["distance"].reshape(shape)

    @staticmethod
    def create_rays_pinhole(*args, **kwargs):
        """Rays (height_px, width_px, 6) of a pinhole camera, one through each
        pixel's centre, their directions of unit depth along the view axis:
        create_rays_pinhole(fov_deg, center, eye, up, width_px, height_px), fov_deg
        the horizontal field of view, or create_rays_pinhole(intrinsic_matrix,
        extrinsic_matrix, width_px, height_px) (3x3 and 4x4, world to camera)."""
        names_look_at = ["fov_deg", "center", "eye", "up", "width_px", "height_px"]
        names_matrices = ["intrinsic_matrix", "extrinsic_matrix", "width_px", "height_px"]
        if "fov_deg" in kwargs or (args and np.ndim(_numpy(args[0], "fov_deg")) == 0):
            values = dict(zip(names_look_at, args), **kwargs)
            return _rays_look_at(**values)
        values = dict(zip(names_matrices, args), **kwargs)
        return _rays_from_matrices(**values)


def _rays_from_matrices(intrinsic_matrix, extrinsic_matrix, width_px, height_px):
    intrinsic = _numpy(intrinsic_matrix, "intrinsic_matrix").astype(np.float64)
    extrinsic = _numpy(extrinsic_matrix, "extrinsic_matrix").astype(np.float64)
    if intrinsic.shape != (3, 3) or extrinsic.shape != (4, 4):
        raise ValueError(f"intrinsic_matrix must be 3x3 and extrinsic_matrix 4x4, got {intrinsic.shape} "
                         f"and {extrinsic.shape}")
    width, height = int(width_px), int(height_px)
    if width <= 0 or height <= 0:
        raise ValueError(f"width_px and height_px must be positive, got {width_px} and {height_px}")
    rotation, translation = extrinsic[:3, :3], extrinsic[:3, 3]
    camera_centre = -rotation.T @ translation
    to_world = (rotation.T @ np.linalg.inv(intrinsic)).astype(np.float32)
    x, y = np.meshgrid(np.arange(width, dtype=np.float32) + 0.5, np.arange(height, dtype=np.float32) + 0.5)
    pixels = np.stack([x, y, np.ones_like(x)], axis=-1)
    rays = np.empty((height, width, 6), dtype=np.float32)
    rays[..., 0:3] = camera_centre.astype(np.float32)
    rays[..., 3:6] = pixels @ to_world.T
    return rays


def _rays_look_at(fov_deg, center, eye, up, width_px, height_px):
    centre = _numpy(center, "center").astype(np.float64).reshape(3)
    eye = _numpy(eye, "eye").astype(np.float64).reshape(3)
    up = _numpy(up, "up").astype(np.float64).reshape(3)
    if not 0 < float(fov_deg) < 180:
        raise ValueError(f"fov_deg must be in (0, 180), got {fov_deg}")
    width, height = int(width_px), int(height_px)
    focal = 0.5 * width / np.tan(0.5 * np.radians(float(fov_deg)))
    intrinsic = np.array([[focal, 0, 0.5 * width], [0, focal, 0.5 * height], [0, 0, 1]])
    forward = (centre - eye) / np.linalg.norm(centre - eye)
    # Open3D's camera axes: x = up x forward, y = forward x x, z = forward.
    x_axis = np.cross(up / np.linalg.norm(up), forward)
    x_axis /= np.linalg.norm(x_axis)
    rotation = np.stack([x_axis, np.cross(forward, x_axis), forward])
    extrinsic = np.eye(4)
    extrinsic[:3, :3], extrinsic[:3, 3] = rotation, -rotation @ eye
    return _rays_from_matrices(intrinsic, extrinsic, width, height)
