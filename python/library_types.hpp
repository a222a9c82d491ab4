// The library's option and statistics types to and from Python, shared by
// the module's classes.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "rtaccel/accelerator.hpp"

namespace rtaccel::python {

namespace py = pybind11;

// "watertight" or "moller-trumbore"; InvalidOptions (ValueError) otherwise.
TriangleTest triangle_test_named(const std::string& name);

// Every field of AccelStats, by its name, with total_bytes and bytes_per_triangle.
py::dict stats_dict(const AccelStats& stats);

}  // namespace rtaccel::python
