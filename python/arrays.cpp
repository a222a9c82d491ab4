#include "arrays.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace rtaccel::python {

namespace {

std::string shape_of(const py::array& array) {
  std::string text = "(";
  for (py::ssize_t d = 0; d < array.ndim(); ++d) text += (d ? ", " : "") + std::to_string(array.shape(d));
  return text + (array.ndim() == 1 ? ",)" : ")");
}

void require_rows(const py::array& array, const char* what, py::ssize_t columns) {
  if (array.ndim() != 2 || array.shape(1) != columns)
    throw std::invalid_argument(std::string(what) + " must have shape (N, " + std::to_string(columns) + "), got " +
                                shape_of(array));
}

bool is_real(const py::array& array) { return array.dtype().kind() == 'f'; }
bool is_integer(const py::array& array) { return array.dtype().kind() == 'i' || array.dtype().kind() == 'u'; }

}  // namespace

std::vector<Ray>& scratch_rays() {
  thread_local std::vector<Ray> rays;
  return rays;
}
std::vector<Hit>& scratch_hits() {
  thread_local std::vector<Hit> hits;
  return hits;
}
std::vector<std::uint8_t>& scratch_flags() {
  thread_local std::vector<std::uint8_t> flags;
  return flags;
}

py::array_t<bool> bool_array(const std::vector<std::uint8_t>& flags) {
  auto out = new_array<bool>(flags.size());
  bool* to = out.mutable_data();
  for (std::size_t i = 0; i < flags.size(); ++i) to[i] = flags[i] != 0;
  return out;
}

TriangleMesh mesh_from_arrays(const py::array& vertices, const py::array& triangles) {
  require_rows(vertices, "vertices", 3);
  require_rows(triangles, "triangles", 3);
  if (!is_real(vertices) && !is_integer(vertices))
    throw std::invalid_argument("vertices must be a real or integer array, got dtype " +
                                std::string(py::str(vertices.dtype())));
  if (!is_integer(triangles))
    throw std::invalid_argument("triangles must be an integer array, got dtype " +
                                std::string(py::str(triangles.dtype())));
  TriangleMesh mesh;
  const auto points = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(vertices);
  mesh.positions.resize(std::size_t(points.shape(0)));
  const float* point = points.data();
  for (Vec3f& position : mesh.positions) {
    position = {point[0], point[1], point[2]};
    point += 3;
  }
  // Indices through int64 (every integer dtype but uint64 fits; uint64
  // values past int64 are caught by the sign check after the cast).
  const auto indices = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(triangles);
  const std::size_t count = std::size_t(indices.shape(0));
  mesh.indices.resize(count);
  const std::int64_t* index = indices.data();
  for (std::size_t t = 0; t < count; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::int64_t value = index[3 * t + std::size_t(k)];
      if (value < 0 || value > std::int64_t{std::numeric_limits<std::uint32_t>::max()})
        throw std::invalid_argument("triangles[" + std::to_string(t) + "] has index " + std::to_string(value) +
                                    ", outside [0, 2^32)");
      mesh.indices[t][std::size_t(k)] = std::uint32_t(value);
    }
  return mesh;
}

std::span<const Ray> rays_from_array(const py::array& rays, std::vector<Ray>& storage) {
  if (rays.ndim() != 2 || (rays.shape(1) != 6 && rays.shape(1) != 8))
    throw std::invalid_argument("rays must have shape (N, 6) (origin, direction) or (N, 8) (origin, tmin, "
                                "direction, tmax), got " + shape_of(rays));
  if (!is_real(rays))
    throw std::invalid_argument("rays must be a real array, got dtype " + std::string(py::str(rays.dtype())));
  const std::size_t count = std::size_t(rays.shape(0));
  const bool in_place = rays.shape(1) == 8 && py::isinstance<py::array_t<float>>(rays) &&
                        (rays.flags() & py::array::c_style) != 0;
  if (in_place) return {static_cast<const Ray*>(rays.data()), count};
  const auto values = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(rays);
  const float* v = values.data();
  storage.resize(count);
  const std::size_t columns = std::size_t(rays.shape(1));
  for (std::size_t i = 0; i < count; ++i, v += columns) {
    Ray& ray = storage[i];
    if (columns == 6) {
      ray.org = {v[0], v[1], v[2]};
      ray.dir = {v[3], v[4], v[5]};
    } else {
      ray.org = {v[0], v[1], v[2]};
      ray.tmin = v[3];
      ray.dir = {v[4], v[5], v[6]};
      ray.tmax = v[7];
    }
  }
  return storage;
}

std::span<const Vec3f> points_from_array(const py::array& points, std::vector<Vec3f>& storage) {
  require_rows(points, "points", 3);
  if (!is_real(points))
    throw std::invalid_argument("points must be a real array, got dtype " + std::string(py::str(points.dtype())));
  const std::size_t count = std::size_t(points.shape(0));
  if (py::isinstance<py::array_t<float>>(points) && (points.flags() & py::array::c_style) != 0)
    return {static_cast<const Vec3f*>(points.data()), count};
  const auto values = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(points);
  storage.resize(count);
  const float* v = values.data();
  for (Vec3f& p : storage) {
    p = {v[0], v[1], v[2]};
    v += 3;
  }
  return storage;
}

std::vector<Vec3f> points_from_array(const py::array& points) {
  std::vector<Vec3f> storage;
  const std::span<const Vec3f> read = points_from_array(points, storage);
  if (read.data() != storage.data()) storage.assign(read.begin(), read.end());
  return storage;
}

}  // namespace rtaccel::python
