// numpy arrays in and out of the library's types, with clear errors for
// wrong shapes, dtypes and values.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rtaccel/geometry.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel::python {

namespace py = pybind11;

// vertices (N, 3) of any real dtype, triangles (M, 3) of any integer dtype
// with every index in [0, 2^32); the triangles may name vertices that do not
// exist (the structures skip such triangles, as they skip NaN and degenerate
// ones). Throws std::invalid_argument (ValueError) otherwise.
TriangleMesh mesh_from_arrays(const py::array& vertices, const py::array& triangles);

// Rays of shape (N, 6) (origin, direction: tmin 0, tmax inf) or (N, 8) (the
// library's Ray: origin, tmin, direction, tmax), any real dtype. A C-ordered
// float32 (N, 8) array is read in place; anything else is converted into
// `storage`. Throws std::invalid_argument for any other shape.
std::span<const Ray> rays_from_array(const py::array& rays, std::vector<Ray>& storage);

// Points of shape (N, 3), any real dtype: a C-ordered float32 array read in
// place, anything else converted into `storage`.
std::span<const Vec3f> points_from_array(const py::array& points, std::vector<Vec3f>& storage);
// The same, always a copy.
std::vector<Vec3f> points_from_array(const py::array& points);

// Each calling thread's buffers between numpy and the library, kept from one
// call to the next: a fresh buffer of a million rays is thousands of page
// faults, which on some machines cost as much as tracing them.
std::vector<Ray>& scratch_rays();
std::vector<Hit>& scratch_hits();
std::vector<std::uint8_t>& scratch_flags();

// A new one-dimensional array of `count` elements, or two-dimensional
// (count, columns) when columns > 0.
template <class T>
py::array_t<T> new_array(std::size_t count, std::size_t columns = 0) {
  if (columns == 0) return py::array_t<T>({py::ssize_t(count)});
  return py::array_t<T>({py::ssize_t(count), py::ssize_t(columns)});
}

// A bool array (N,) of any-hit flags.
py::array_t<bool> bool_array(const std::vector<std::uint8_t>& flags);

// out[name]: one value per record (columns 0), or `columns` per record, from
// value(record, column).
template <class T, class Record, class Value>
void put_array(py::dict& out, const char* name, const std::vector<Record>& records, std::size_t columns,
               Value&& value) {
  auto array = new_array<T>(records.size(), columns);
  T* to = array.mutable_data();
  const std::size_t width = columns > 0 ? columns : 1;
  for (const Record& record : records)
    for (std::size_t c = 0; c < width; ++c) *to++ = value(record, c);
  out[name] = array;
}

// The prim and uv arrays of hits or closest points.
template <class Record>
void put_prim_and_uv(py::dict& out, const std::vector<Record>& records) {
  put_array<std::uint32_t>(out, "prim", records, 0, [](const Record& r, std::size_t) { return r.prim; });
  put_array<float>(out, "uv", records, 2, [](const Record& r, std::size_t c) { return c == 0 ? r.u : r.v; });
}

}  // namespace rtaccel::python
