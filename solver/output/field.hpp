// The velocity without the lattice's padding ([c][z][y][x], as velocity.npy holds it), and the
// relative difference of two of them: converge's tables and tradeoff's errors.
#pragma once
#include <filesystem>
#include <vector>

#include "solver/ranks/ib_solver.hpp"

namespace ff {

struct velocity_field {
  int n = 0;
  std::vector<double> u;                         // [c][z][y][x]
  double at(int c, int i, int j, int k) const {  // periodic
    const auto w = [&](int v) { return ((v % n) + n) % n; };
    return u[((size_t(c) * n + w(k)) * n + w(j)) * n + w(i)];
  }
  // Trilinear (periodic) at (x, y, z); exact at the lattice's own nodes (so injection from a
  // grid 2N, 4N... is this too).
  double sample(int c, double x, double y, double z) const;
};

template <class T>
velocity_field unpadded_velocity(ib_solver<T>& s) {
  const grid_shape& g = s.shape();
  velocity_field f;
  f.n = g.n;
  f.u.resize(size_t(3) * g.n * g.n * g.n);
  s.each_plane([&](int k, const T* const* q) {
    for (int c = 0; c < 3; ++c)
      for (int j = 0; j < g.n; ++j)
        for (int i = 0; i < g.n; ++i)
          f.u[((size_t(c) * g.n + k) * g.n + j) * g.n + i] = double(q[c][i + g.sy * j]);
  });
  return f;
}

// From an .npy of shape (3, N, N, N); input_error when it is not one.
velocity_field load_velocity(const std::filesystem::path& file);

struct rel_norms {
  double L1, L2, Max;
};
// |u - ref| / |ref| on u's nodes, ref sampled there; norms of the difference's magnitude
// (L1 = sum |.| h^3, L2 = sqrt(sum |.|^2 h^3), Max). Nodes with cut[q] set (q = i + n (j + n k))
// are left out.
rel_norms relative_difference(const velocity_field& u, const velocity_field& ref,
                              const std::vector<char>* cut = nullptr);

}  // namespace ff
