// rtaccel.Scene: the library's scenes (rtaccel/scene.hpp) in Python.
#pragma once

#include <pybind11/pybind11.h>

namespace rtaccel::python {

void bind_scene(pybind11::module_& m);

}  // namespace rtaccel::python
