// 3-vectors and 3x3 matrices written out without loops (the paper's "no DO loops of length 3").
#pragma once
#include <cmath>

namespace ff {

template <class T>
struct vec3 {
  T x, y, z;
};

template <class T>
struct mat3 {
  T a[3][3];
};

template <class T>
vec3<T> operator+(vec3<T> p, vec3<T> q) {
  return {p.x + q.x, p.y + q.y, p.z + q.z};
}
template <class T>
vec3<T> operator-(vec3<T> p, vec3<T> q) {
  return {p.x - q.x, p.y - q.y, p.z - q.z};
}
template <class T>
vec3<T> operator*(T s, vec3<T> p) {
  return {s * p.x, s * p.y, s * p.z};
}
template <class T>
T dot(vec3<T> p, vec3<T> q) {
  return p.x * q.x + p.y * q.y + p.z * q.z;
}
template <class T>
vec3<T> cross(vec3<T> p, vec3<T> q) {
  return {p.y * q.z - p.z * q.y, p.z * q.x - p.x * q.z, p.x * q.y - p.y * q.x};
}
template <class T>
T norm(vec3<T> p) {
  using std::sqrt;  // xsimd::sqrt for batches, by argument-dependent lookup
  return sqrt(dot(p, p));
}

template <class T>
mat3<T> identity3() {
  return {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
}

template <class T>
vec3<T> operator*(const mat3<T>& m, vec3<T> v) {
  return {m.a[0][0] * v.x + m.a[0][1] * v.y + m.a[0][2] * v.z,
          m.a[1][0] * v.x + m.a[1][1] * v.y + m.a[1][2] * v.z,
          m.a[2][0] * v.x + m.a[2][1] * v.y + m.a[2][2] * v.z};
}

template <class T>
mat3<T> operator*(const mat3<T>& p, const mat3<T>& q) {
  mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.a[i][j] = p.a[i][0] * q.a[0][j] + p.a[i][1] * q.a[1][j] + p.a[i][2] * q.a[2][j];
  return r;
}

template <class T>
mat3<T> operator+(const mat3<T>& p, const mat3<T>& q) {
  mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.a[i][j] = p.a[i][j] + q.a[i][j];
  return r;
}

template <class T>
mat3<T> operator-(const mat3<T>& p, const mat3<T>& q) {
  mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.a[i][j] = p.a[i][j] - q.a[i][j];
  return r;
}

template <class T>
mat3<T> operator*(T s, const mat3<T>& p) {
  mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.a[i][j] = s * p.a[i][j];
  return r;
}

// Inverse by cofactors (the blocks here are symmetric positive definite, well conditioned).
template <class T>
[[gnu::always_inline]] inline mat3<T> inverse(const mat3<T>& m) {
  const auto& a = m.a;
  mat3<T> c;
  c.a[0][0] = a[1][1] * a[2][2] - a[1][2] * a[2][1];
  c.a[0][1] = a[0][2] * a[2][1] - a[0][1] * a[2][2];
  c.a[0][2] = a[0][1] * a[1][2] - a[0][2] * a[1][1];
  c.a[1][0] = a[1][2] * a[2][0] - a[1][0] * a[2][2];
  c.a[1][1] = a[0][0] * a[2][2] - a[0][2] * a[2][0];
  c.a[1][2] = a[0][2] * a[1][0] - a[0][0] * a[1][2];
  c.a[2][0] = a[1][0] * a[2][1] - a[1][1] * a[2][0];
  c.a[2][1] = a[0][1] * a[2][0] - a[0][0] * a[2][1];
  c.a[2][2] = a[0][0] * a[1][1] - a[0][1] * a[1][0];
  const T det = a[0][0] * c.a[0][0] + a[0][1] * c.a[1][0] + a[0][2] * c.a[2][0];
  return (T(1) / det) * c;
}

}  // namespace ff
