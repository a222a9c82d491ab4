"""A RayMeshIntersector with the methods of trimesh's (trimesh.ray), on
rtaccel: intersects_id, intersects_location, intersects_first,
intersects_any and contains_points.

Multiple hits are every crossing of the ray once (rtaccel.AllHits), exact
where a ray passes through an edge or a corner that triangles share: no
offset-and-requery, so none is missed or doubled. Rays start at their
origins (t >= 0) and have no end."""
import numpy as np

from ._core import MISS, Accelerator, AllHits, Mesh


def _rows(value, what):
    array = np.asarray(value, dtype=np.float64)
    if array.ndim == 1 and array.shape == (3,):
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"{what} must have shape (n, 3), got {np.shape(value)}")
    return array


class RayMeshIntersector:
    """Ray queries against one mesh: a trimesh.Trimesh (its vertices and faces)
    or vertices (n, 3) and faces (m, 3)."""

    def __init__(self, mesh, faces=None, threads=0):
        if faces is None:
            vertices, faces = mesh.vertices, mesh.faces
        else:
            vertices = mesh
        self._vertices = np.asarray(vertices, dtype=np.float32)
        self._mesh = Mesh(self._vertices, np.asarray(faces))
        self._threads = threads
        self._closest = None
        self._all = None

    def _rays(self, ray_origins, ray_directions):
        origins = _rows(ray_origins, "ray_origins")
        directions = _rows(ray_directions, "ray_directions")
        if len(origins) != len(directions):
            raise ValueError(f"{len(origins)} ray origins but {len(directions)} directions")
        return np.hstack([origins, directions]).astype(np.float32)

    def _closest_query(self):
        if self._closest is None:
            self._closest = Accelerator(self._mesh, threads=self._threads)
        return self._closest

    def _all_query(self):
        if self._all is None:
            self._all = AllHits(self._mesh, threads=self._threads)
        return self._all

    def intersects_id(self, ray_origins, ray_directions, multiple_hits=True, max_hits=None,
                      return_locations=False):
        """The triangles the rays hit: index_tri, index_ray (and locations, when
        return_locations), every crossing of each ray or (multiple_hits False) its
        first; max_hits keeps each ray's nearest that many."""
        rays = self._rays(ray_origins, ray_directions)
        if multiple_hits:
            found = self._all_query().hits(rays)
            index_ray, index_tri, t = found["ray"], found["prim"], found["t"]
            if max_hits is not None:
                # Hits come ray by ray, nearest first: keep each ray's first max_hits.
                starts = np.searchsorted(index_ray, index_ray, side="left")
                keep = np.arange(len(index_ray)) - starts < int(max_hits)
                index_ray, index_tri, t = index_ray[keep], index_tri[keep], t[keep]
        else:
            hits = self._closest_query().intersect(rays)
            index_ray = np.nonzero(hits["prim"] != MISS)[0].astype(np.uint32)
            index_tri, t = hits["prim"][index_ray], hits["t"][index_ray]
        index_tri, index_ray = index_tri.astype(np.int64), index_ray.astype(np.int64)
        if not return_locations:
            return index_tri, index_ray
        locations = rays[index_ray, 0:3].astype(np.float64) + t[:, None] * rays[index_ray, 3:6]
        return index_tri, index_ray, locations

    def intersects_location(self, ray_origins, ray_directions, multiple_hits=True):
        """Where the rays hit: locations (k, 3), index_ray (k,), index_tri (k,)."""
        index_tri, index_ray, locations = self.intersects_id(ray_origins, ray_directions,
                                                             multiple_hits=multiple_hits, return_locations=True)
        return locations, index_ray, index_tri

    def intersects_first(self, ray_origins, ray_directions):
        """The first triangle each ray hits, -1 where it hits none."""
        hits = self._closest_query().intersect(self._rays(ray_origins, ray_directions))
        return np.where(hits["prim"] == MISS, -1, hits["prim"].astype(np.int64))

    def intersects_any(self, ray_origins, ray_directions):
        """Whether each ray hits the mesh."""
        return self._closest_query().occluded(self._rays(ray_origins, ray_directions))

    def contains_points(self, points):
        """Whether each point lies inside the (closed) mesh: an odd number of
        crossings of a ray from it."""
        points = _rows(points, "points")
        direction = np.broadcast_to(np.array([0.4395064455, 0.617598629942, 0.652231566745]), points.shape)
        return self._all_query().count(self._rays(points, direction)) % 2 == 1
