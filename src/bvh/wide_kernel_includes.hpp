// What wide_kernel.hpp uses, included (and so compiled for the baseline)
// before a kernel translation unit opens its instruction-set namespace.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <type_traits>
#include <utility>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/traverse.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"
#include "rtaccel/ray_box.hpp"
#include "rtaccel/triangle.hpp"
#include "ray_order.hpp"
#include "wide_kernels.hpp"
