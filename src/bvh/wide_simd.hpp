// The few SIMD operations the wide-BVH kernel needs, over GCC/Clang vector
// extensions so that the same source compiles to SSE2, AVX2 or plain scalar
// code. Included inside a kernel namespace (see wide_kernel.hpp); the AVX2
// translation unit defines RTACCEL_KERNEL_AVX2 1 and compiles this under
// target("avx2"), the portable one under the build's baseline.
//
// Every operation is the IEEE single-precision operation the scalar code
// performs, lane by lane, and nothing is fused: the kernel's hits must be
// bit-identical to the scalar structures' (the fuzzer checks this), so no
// FMA and no reciprocal approximations.
#pragma once
// (no includes: wide_kernel.hpp includes what this needs before opening the namespace)

using Float4 = float __attribute__((vector_size(16)));
using Int4 = std::int32_t __attribute__((vector_size(16)));
using Float8 = float __attribute__((vector_size(32)));
using Int8 = std::int32_t __attribute__((vector_size(32)));

template <int Width>
struct Lanes;
template <>
struct Lanes<4> {
  using F = Float4;
  using I = Int4;
};
template <>
struct Lanes<8> {
  using F = Float8;
  using I = Int8;
};

// An initializer of equal elements, which compilers turn into one
// broadcast (a loop over lanes became a chain of inserts).
template <class F>
[[gnu::always_inline]] inline F splat(float value) {
  if constexpr (sizeof(F) == 32) {
    return F{value, value, value, value, value, value, value, value};
  } else {
    return F{value, value, value, value};
  }
}

// Aligned loads through may_alias types: a memcpy into a vector made GCC
// round-trip every node row through the stack.
using Float4Alias = float __attribute__((vector_size(16), may_alias));
using Float8Alias = float __attribute__((vector_size(32), may_alias));
using Int4Alias = std::int32_t __attribute__((vector_size(16), may_alias));

template <class F>
[[gnu::always_inline]] inline F load(const float* aligned) {
  if constexpr (sizeof(F) == 32) {
    return *reinterpret_cast<const Float8Alias*>(aligned);
  } else {
    return *reinterpret_cast<const Float4Alias*>(aligned);
  }
}
[[gnu::always_inline]] inline Int4 load_int4(const std::uint32_t* aligned) {
  return *reinterpret_cast<const Int4Alias*>(aligned);
}

template <class F, class I>
[[gnu::always_inline]] inline F select(I mask, F if_set, F if_clear) {
  return reinterpret_cast<F>((reinterpret_cast<I>(if_set) & mask) | (reinterpret_cast<I>(if_clear) & ~mask));
}

// candidate > current ? candidate : current, lane by lane: entry_max of
// ray_box.hpp, where a NaN candidate leaves the current value. MAXPS has
// exactly these semantics (its second operand wins unless the first is
// greater).
template <class F>
[[gnu::always_inline]] inline F max_keep(F candidate, F current) {
#if RTACCEL_KERNEL_AVX2
  if constexpr (sizeof(F) == 32) return reinterpret_cast<F>(_mm256_max_ps(candidate, current));
#endif
#if defined(__SSE2__)
  if constexpr (sizeof(F) == 16) return reinterpret_cast<F>(_mm_max_ps(candidate, current));
#endif
  using I = decltype(candidate > current);
  return select<F, I>(candidate > current, candidate, current);
}

// candidate < current ? candidate : current (exit_min of ray_box.hpp; MINPS).
template <class F>
[[gnu::always_inline]] inline F min_keep(F candidate, F current) {
#if RTACCEL_KERNEL_AVX2
  if constexpr (sizeof(F) == 32) return reinterpret_cast<F>(_mm256_min_ps(candidate, current));
#endif
#if defined(__SSE2__)
  if constexpr (sizeof(F) == 16) return reinterpret_cast<F>(_mm_min_ps(candidate, current));
#endif
  using I = decltype(candidate < current);
  return select<F, I>(candidate < current, candidate, current);
}

template <class F>
[[gnu::always_inline]] inline F absolute(F value) {
  using I = decltype(value < value);
  return reinterpret_cast<F>(reinterpret_cast<I>(value) & 0x7FFFFFFF);
}

using UInt4 = std::uint32_t __attribute__((vector_size(16)));
[[gnu::always_inline]] inline UInt4 splat_uint4(std::uint32_t value) { return UInt4{value, value, value, value}; }
[[gnu::always_inline]] inline UInt4 as_uint4(Float4 value) { return reinterpret_cast<UInt4>(value); }
// Lane by lane unsigned maximum (PMAXUD where SSE4.1 is there).
[[gnu::always_inline]] inline UInt4 unsigned_max(UInt4 a, UInt4 b) {
#if RTACCEL_KERNEL_AVX2 || defined(__SSE4_1__)
  return reinterpret_cast<UInt4>(_mm_max_epu32(reinterpret_cast<__m128i>(a), reinterpret_cast<__m128i>(b)));
#else
  return a > b ? a : b;
#endif
}

// Bit i set where lane i of a comparison mask is set (all ones).
template <class I>
[[gnu::always_inline]] inline unsigned mask_bits(I mask) {
#if RTACCEL_KERNEL_AVX2
  if constexpr (sizeof(I) == 32) return static_cast<unsigned>(_mm256_movemask_ps(reinterpret_cast<__m256>(mask)));
#endif
#if defined(__SSE2__)
  if constexpr (sizeof(I) == 16) return static_cast<unsigned>(_mm_movemask_ps(reinterpret_cast<__m128>(mask)));
  if constexpr (sizeof(I) == 32) {
    const Int4 low = {mask[0], mask[1], mask[2], mask[3]}, high = {mask[4], mask[5], mask[6], mask[7]};
    return static_cast<unsigned>(_mm_movemask_ps(reinterpret_cast<__m128>(low))) |
           static_cast<unsigned>(_mm_movemask_ps(reinterpret_cast<__m128>(high))) << 4;
  }
#endif
  unsigned bits = 0;
  for (int i = 0; i < int(sizeof(I) / sizeof(std::int32_t)); ++i) bits |= unsigned(mask[i] < 0) << i;
  return bits;
}
