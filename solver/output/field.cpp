// Sampling and comparing velocity fields.
#include "solver/output/field.hpp"

#include <algorithm>
#include <cmath>

#include "solver/output/frames.hpp"

namespace ff {

double velocity_field::sample(int c, double x, double y, double z) const {
  const double X[3] = {x * n, y * n, z * n};
  int I[3];
  double f[3];
  for (int a = 0; a < 3; ++a) {
    I[a] = int(std::floor(X[a] + 1e-9));
    f[a] = std::max(0.0, X[a] - I[a]);
  }
  double v = 0;
  for (int d = 0; d < 8; ++d) {
    const int b[3] = {d & 1, (d >> 1) & 1, d >> 2};
    double wt = 1;
    for (int a = 0; a < 3; ++a) wt *= b[a] ? f[a] : 1 - f[a];
    if (wt != 0) v += wt * at(c, I[0] + b[0], I[1] + b[1], I[2] + b[2]);
  }
  return v;
}

velocity_field load_velocity(const std::filesystem::path& file) {
  velocity_field f;
  std::vector<int> shape;
  f.u = read_npy(file, shape);
  if (shape.size() != 4 || shape[0] != 3 || shape[1] != shape[2] || shape[2] != shape[3])
    throw input_error(file.string() + ": not a velocity field (3, N, N, N)");
  f.n = shape[1];
  return f;
}

rel_norms relative_difference(const velocity_field& u, const velocity_field& ref,
                              const std::vector<char>* cut) {
  const int n = u.n;
  double d1 = 0, d2 = 0, dm = 0, r1 = 0, r2 = 0, rm = 0;  // h^3 cancels in the quotients
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        if (cut && (*cut)[i + size_t(n) * (j + size_t(n) * k)]) continue;
        double e = 0, g = 0;
        for (int c = 0; c < 3; ++c) {
          const double r = ref.sample(c, double(i) / n, double(j) / n, double(k) / n);
          const double du = u.at(c, i, j, k) - r;
          e += du * du, g += r * r;
        }
        d1 += std::sqrt(e), d2 += e, dm = std::max(dm, std::sqrt(e));
        r1 += std::sqrt(g), r2 += g, rm = std::max(rm, std::sqrt(g));
      }
  return {d1 / r1, std::sqrt(d2 / r2), dm / rm};
}

}  // namespace ff
