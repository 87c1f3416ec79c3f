// xsimd types of the vectorized kernels: full-width batches (AVX-512: 8 doubles, 16 floats) for
// lanes over independent instances, 4-wide batches for the x-run of a delta stencil.
#pragma once
#include <cstdint>
#include <type_traits>
#include <xsimd/xsimd.hpp>

namespace ff::simd {

template <class T>
using vec = xsimd::batch<T>;  // the compile-time default architecture (-march=native)

template <class T>
constexpr int width = int(vec<T>::size);

// Four consecutive lattice values along x: 256 bits of double, 128 bits of float.
template <class T>
using quad = xsimd::batch<T, std::conditional_t<sizeof(T) == 8, xsimd::fma3<xsimd::avx2>,
                                                xsimd::sse4_2>>;
static_assert(quad<double>::size == 4 && quad<float>::size == 4, "quad must hold 4 values");

// Integer lanes matching vec<T>: gather and scatter indices.
template <class T>
using ivec = xsimd::batch<std::conditional_t<sizeof(T) == 8, std::int64_t, std::int32_t>>;

template <class T>
vec<T> load(const T* p) { return xsimd::load_unaligned(p); }
template <class T>
vec<T> load_a(const T* p) { return xsimd::load_aligned(p); }
template <class T>
quad<T> qload(const T* p) { return quad<T>::load_unaligned(p); }
template <class T>
quad<T> qload_a(const T* p) { return quad<T>::load_aligned(p); }
template <class T>
void store(T* p, const vec<T>& v) { v.store_unaligned(p); }
template <class T>
void store_a(T* p, const vec<T>& v) { v.store_aligned(p); }

}  // namespace ff::simd
