// Regions of a translation unit compiled for a wider instruction set than
// the build's baseline, for code chosen at run time by CPU detection (the
// wide-BVH kernels, the closest-point walk). Open one after every #include,
// so that no inline function of a header is compiled for the wider set (the
// baseline code may call it), and close it before the end of the file.
// RTACCEL_HAS_ISA_REGIONS is 0 where the compiler cannot do this.
#pragma once

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define RTACCEL_HAS_ISA_REGIONS 1
#if defined(__clang__)
#define RTACCEL_BEGIN_AVX2_REGION \
  _Pragma("clang attribute push(__attribute__((target(\"avx2\"))), apply_to = function)")
#define RTACCEL_BEGIN_AVX512_REGION \
  _Pragma("clang attribute push(__attribute__((target(\"avx2,avx512f,avx512dq,avx512vl,avx512bw\"))), apply_to = function)")
#define RTACCEL_END_ISA_REGION _Pragma("clang attribute pop")
#else
#define RTACCEL_BEGIN_AVX2_REGION _Pragma("GCC push_options") _Pragma("GCC target(\"avx2\")")
#define RTACCEL_BEGIN_AVX512_REGION \
  _Pragma("GCC push_options") _Pragma("GCC target(\"avx2,avx512f,avx512dq,avx512vl,avx512bw\")")
#define RTACCEL_END_ISA_REGION _Pragma("GCC pop_options")
#endif
#else
#define RTACCEL_HAS_ISA_REGIONS 0
#endif
