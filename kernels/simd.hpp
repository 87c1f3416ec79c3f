// xsimd types of the vectorized kernels: full-width batches (AVX-512: 8 doubles, 16 floats) for
// lanes over independent instances, 4-wide batches for the x-run of a delta stencil.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>

// GCC 12's AVX-512 intrinsics read an undefined register on purpose (_mm512_undefined_*),
// which its own -Wuninitialized reports at every inlined use (GCC bug 105593, fixed in 13):
// silenced here, at the one place the intrinsics and xsimd come in, for their lines only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>

#include <xsimd/xsimd.hpp>
#pragma GCC diagnostic pop

// Forces a small kernel lambda inline into the loop that calls it (GCC leaves generic lambdas
// called per vector out of line, a call per 64 bytes).
#define FF_INLINE __attribute__((always_inline))

namespace ff::simd {

template <class T>
using vec = xsimd::batch<T>;  // the compile-time default architecture (-march=native)

template <class T>
constexpr int width = int(vec<T>::size);

// Four consecutive lattice values along x: 256 bits of double, 128 bits of float.
template <class T>
using quad =
    xsimd::batch<T, std::conditional_t<sizeof(T) == 8, xsimd::fma3<xsimd::avx2>, xsimd::sse4_2>>;
static_assert(quad<double>::size == 4 && quad<float>::size == 4, "quad must hold 4 values");

// Integer lanes matching vec<T>: gather and scatter indices.
template <class T>
using ivec = xsimd::batch<std::conditional_t<sizeof(T) == 8, std::int64_t, std::int32_t>>;

// x y + z rounded once, on every width. xsimd 8.1's fma is a multiply and an add (two
// roundings, twice the latency) on AVX-512 batches and on the SSE quads of float; this calls
// the fused instruction of the register's width.
template <class T, class A>
xsimd::batch<T, A> fmadd(const xsimd::batch<T, A>& x, const xsimd::batch<T, A>& y,
                         const xsimd::batch<T, A>& z) {
  // The register by its width and T (a vector type as a template argument loses its
  // attributes: GCC's -Wignored-attributes).
  constexpr std::size_t bytes = sizeof(typename xsimd::batch<T, A>::register_type);
  constexpr bool d = std::is_same_v<T, double>, f = std::is_same_v<T, float>;
#if defined(__AVX512F__)
  if constexpr (bytes == 64 && d) return _mm512_fmadd_pd(x, y, z);
  if constexpr (bytes == 64 && f) return _mm512_fmadd_ps(x, y, z);
#endif
#if defined(__FMA__)
  if constexpr (bytes == 32 && d) return _mm256_fmadd_pd(x, y, z);
  if constexpr (bytes == 32 && f) return _mm256_fmadd_ps(x, y, z);
  if constexpr (bytes == 16 && d) return _mm_fmadd_pd(x, y, z);
  if constexpr (bytes == 16 && f) return _mm_fmadd_ps(x, y, z);
#endif
  return xsimd::fma(x, y, z);
}

// s[c] = the sum of the four lanes of a_c, c < 3: the three horizontal sums of one point's
// gathered components at once (two pairwise adds across the quads, one across halves).
inline void hadd3(const quad<double>& a0, const quad<double>& a1, const quad<double>& a2,
                  double s[3]) {
  const __m256d h01 = _mm256_hadd_pd(a0, a1), h22 = _mm256_hadd_pd(a2, a2);
  const __m256d t =
      _mm256_add_pd(_mm256_permute2f128_pd(h01, h22, 0x20), _mm256_permute2f128_pd(h01, h22, 0x31));
  alignas(32) double o[4];
  _mm256_store_pd(o, t);
  s[0] = o[0], s[1] = o[1], s[2] = o[2];
}
inline void hadd3(const quad<float>& a0, const quad<float>& a1, const quad<float>& a2, float s[3]) {
  s[0] = xsimd::hadd(a0), s[1] = xsimd::hadd(a1), s[2] = xsimd::hadd(a2);
}

template <class T>
vec<T> load(const T* p) {
  return xsimd::load_unaligned(p);
}
template <class T>
vec<T> load_a(const T* p) {
  return xsimd::load_aligned(p);
}
template <class T>
quad<T> qload(const T* p) {
  return quad<T>::load_unaligned(p);
}
template <class T>
quad<T> qload_a(const T* p) {
  return quad<T>::load_aligned(p);
}
template <class T>
void store(T* p, const vec<T>& v) {
  v.store_unaligned(p);
}
template <class T>
void store_a(T* p, const vec<T>& v) {
  v.store_aligned(p);
}

// dst = src, count values (a multiple of 64 bytes, both 64-byte aligned) with non-temporal stores:
// dst goes to memory without being read first (a plane leaving a pass's window), then a fence.
template <class T>
void stream_copy(T* dst, const T* src, std::ptrdiff_t count) {
#ifdef __AVX512F__
  const char* s = reinterpret_cast<const char*>(src);
  char* d = reinterpret_cast<char*>(dst);
  for (std::ptrdiff_t b = 0; b < count * std::ptrdiff_t(sizeof(T)); b += 64)
    _mm512_stream_si512(reinterpret_cast<__m512i*>(d + b),
                        _mm512_load_si512(reinterpret_cast<const __m512i*>(s + b)));
  _mm_sfence();
#else
  std::copy(src, src + count, dst);
#endif
}

// The lanes of W / 2 values, each twice: {t0, t0, t1, t1, ...} (a table of Fourier modes
// applied to the re and im lanes of each).
template <class T>
vec<T> load_twice(const T* t) {
  alignas(64) T buf[width<T>];
  for (int i = 0; i < width<T>; ++i) buf[i] = t[i / 2];
  return load_a(buf);
}
#ifdef __AVX512F__
template <>
inline vec<double> load_twice(const double* t) {
  const __m512i idx = _mm512_setr_epi64(0, 0, 1, 1, 2, 2, 3, 3);
  return _mm512_permutexvar_pd(idx, _mm512_castpd256_pd512(_mm256_loadu_pd(t)));
}
template <>
inline vec<float> load_twice(const float* t) {
  const __m512i idx = _mm512_setr_epi32(0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7);
  return _mm512_permutexvar_ps(idx, _mm512_castps256_ps512(_mm256_loadu_ps(t)));
}
#endif

// q[4 p + a] = w_a[p], p < n (a batch's x-weights, each point's contiguous): per 8 points, one
// round of in-lane unpacks and two of two-source permutes with AVX-512. n: a multiple of 8;
// w_a and q 64-byte aligned.
template <class T>
void transpose_4xn(const T* w0, const T* w1, const T* w2, const T* w3, T* q, int n) {
  for (int p = 0; p < n; ++p)
    q[4 * p] = w0[p], q[4 * p + 1] = w1[p], q[4 * p + 2] = w2[p], q[4 * p + 3] = w3[p];
}
inline void transpose_4xn(const double* w0, const double* w1, const double* w2, const double* w3,
                          double* q, int n) {
#ifdef __AVX512F__
  const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11);
  const __m512i hi = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
  const __m512i p0 = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
  const __m512i p1 = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  for (int p = 0; p < n; p += 8) {
    const __m512d r0 = _mm512_load_pd(w0 + p), r1 = _mm512_load_pd(w1 + p);
    const __m512d r2 = _mm512_load_pd(w2 + p), r3 = _mm512_load_pd(w3 + p);
    const __m512d t0 = _mm512_unpacklo_pd(r0, r1), t1 = _mm512_unpackhi_pd(r0, r1);
    const __m512d t2 = _mm512_unpacklo_pd(r2, r3), t3 = _mm512_unpackhi_pd(r2, r3);
    const __m512d e0 = _mm512_permutex2var_pd(t0, lo, t2);  // points p, p + 2
    const __m512d e1 = _mm512_permutex2var_pd(t0, hi, t2);  // p + 4, p + 6
    const __m512d o0 = _mm512_permutex2var_pd(t1, lo, t3);  // p + 1, p + 3
    const __m512d o1 = _mm512_permutex2var_pd(t1, hi, t3);  // p + 5, p + 7
    _mm512_store_pd(q + 4 * p, _mm512_permutex2var_pd(e0, p0, o0));
    _mm512_store_pd(q + 4 * p + 8, _mm512_permutex2var_pd(e0, p1, o0));
    _mm512_store_pd(q + 4 * p + 16, _mm512_permutex2var_pd(e1, p0, o1));
    _mm512_store_pd(q + 4 * p + 24, _mm512_permutex2var_pd(e1, p1, o1));
  }
#else
  transpose_4xn<double>(w0, w1, w2, w3, q, n);
#endif
}

// dst[c * ds + r] = src[r * ss + c] for an 8 x 8 block of doubles: in registers with AVX-512
// (unpack within 128-bit lanes, then two rounds of two-source permutes), else by elements. With
// z: rows r >= r0 get x0[c] z[r * zs + c] added first (a product, then a sum: two roundings).
template <class T>
void transpose8_scalar(const T* src, std::ptrdiff_t ss, T* dst, std::ptrdiff_t ds, const T* x0,
                       const T* z, std::ptrdiff_t zs, int r0) {
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 8; ++c)
      dst[c * ds + r] = z && r >= r0 ? src[r * ss + c] + x0[c] * z[r * zs + c] : src[r * ss + c];
}
inline __attribute__((always_inline)) void transpose8(const double* src, std::ptrdiff_t ss,
                                                      double* dst, std::ptrdiff_t ds,
                                                      const double* x0 = nullptr,
                                                      const double* z = nullptr,
                                                      std::ptrdiff_t zs = 0, int r0 = 0) {
#ifdef __AVX512F__
  __m512d r[8], t[8], u[8];  // fully unrolled: registers, not the stack
#pragma GCC unroll 8
  for (int i = 0; i < 8; ++i) r[i] = _mm512_loadu_pd(src + i * ss);
  if (z) {
    const __m512d x = _mm512_loadu_pd(x0);
    if (r0 == 0) r[0] = _mm512_add_pd(r[0], _mm512_mul_pd(x, _mm512_loadu_pd(z)));
#pragma GCC unroll 8
    for (int i = 1; i < 8; ++i)
      r[i] = _mm512_add_pd(r[i], _mm512_mul_pd(x, _mm512_loadu_pd(z + i * zs)));
  }
  for (int i = 0; i < 4; ++i) {
    t[2 * i] = _mm512_unpacklo_pd(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm512_unpackhi_pd(r[2 * i], r[2 * i + 1]);
  }
  const __m512i i1 = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i i2 = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  const __m512i i3 = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
  const __m512i i4 = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  for (int h = 0; h < 2; ++h) {  // rows 0-3 and 4-7
    u[4 * h + 0] = _mm512_permutex2var_pd(t[4 * h + 0], i1, t[4 * h + 2]);
    u[4 * h + 1] = _mm512_permutex2var_pd(t[4 * h + 1], i1, t[4 * h + 3]);
    u[4 * h + 2] = _mm512_permutex2var_pd(t[4 * h + 0], i2, t[4 * h + 2]);
    u[4 * h + 3] = _mm512_permutex2var_pd(t[4 * h + 1], i2, t[4 * h + 3]);
  }
  for (int c = 0; c < 4; ++c) {
    _mm512_storeu_pd(dst + c * ds, _mm512_permutex2var_pd(u[c], i3, u[c + 4]));
    _mm512_storeu_pd(dst + (c + 4) * ds, _mm512_permutex2var_pd(u[c], i4, u[c + 4]));
  }
#else
  transpose8_scalar(src, ss, dst, ds, x0, z, zs, r0);
#endif
}
inline void transpose8(const float* src, std::ptrdiff_t ss, float* dst, std::ptrdiff_t ds,
                       const float* x0 = nullptr, const float* z = nullptr, std::ptrdiff_t zs = 0,
                       int r0 = 0) {
  transpose8_scalar(src, ss, dst, ds, x0, z, zs, r0);
}

}  // namespace ff::simd
