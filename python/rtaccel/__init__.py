"""Ray queries against triangle meshes, on the rtaccel library.

Mesh, Accelerator (closest and any hit over arrays of rays, every structure
of the library), ClosestPoints (nearest surface points) and an
Open3D-compatible RaycastingScene. numpy arrays in and out."""
from ._core import MISS, Accelerator, ClosestPoints, Mesh, accelerator_names
from .open3d_compat import RaycastingScene

__all__ = ["MISS", "Accelerator", "ClosestPoints", "Mesh", "RaycastingScene", "accelerator_names"]
