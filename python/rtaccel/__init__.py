"""Ray queries against triangle meshes, on the rtaccel library.

Mesh, Accelerator (closest and any hit over arrays of rays, every structure
of the library), Scene (many meshes and instances, refit at commit),
AllHits (every crossing once), ClosestPoints (nearest surface points), an
Open3D-compatible RaycastingScene and a trimesh-style RayMeshIntersector.
numpy arrays in and out."""
from ._core import MISS, Accelerator, AllHits, ClosestPoints, Mesh, Scene, accelerator_names
from .open3d_compat import RaycastingScene
from .trimesh_compat import RayMeshIntersector

__all__ = ["MISS", "Accelerator", "AllHits", "ClosestPoints", "Mesh", "RayMeshIntersector", "RaycastingScene",
           "Scene", "accelerator_names"]
