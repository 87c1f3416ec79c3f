// The lattice as the step sees it when it is shared among parts (processes): part r holds the
// z-planes [k0, k1) with the ghost planes its stencils reach, solves the Poisson z-systems of
// the rows [k0, k1) of every plane, and owns some fibers (fiber_share.hpp). Everything the step
// asks of the other parts goes through this class and the two it makes: ghost planes, the
// spectrum's transposes, per-plane values in plane order, a max over the parts, the markers'
// routes and the z-lines of the ADI sweep. Each moves values exactly as they are (no sum changes
// its order): the state is bitwise that of one part for any count. The class's own methods are
// the whole lattice in one part, where nothing moves; solver/ranks/ holds the ranks' version.
#pragma once
#include <omp.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "kernels/adi.hpp"
#include "kernels/poisson.hpp"
#include "layout/grid.hpp"
#include "solver/step/fiber_markers.hpp"

namespace ff {

// What the exchanges move, for the bytes-per-step figures.
enum exchange_kind {
  ex_transpose_poisson,
  ex_ghosts,
  ex_markers,
  ex_outputs,
  ex_pipeline_adi,
  ex_kinds
};
inline const char* exchange_name(int kind) {
  static const char* names[] = {"transpose_poisson", "ghost_planes", "markers", "outputs",
                                "pipeline_adi_z"};
  return names[kind];
}

// The fiber points' two homes: their owner (Newton, the update: fm) and the markers the lattice
// of a part's planes sees (interpolation, spreading), sorted by cell. One part: the same markers.
template <class T>
class marker_routes {
 public:
  explicit marker_routes(fiber_markers<T>& fm) : fm_(fm) {}
  virtual ~marker_routes() = default;
  // X^n of the owned points to the lattice's markers, sorted by cell.
  virtual void route(T h) { fm_.sort(h); }
  virtual marker_set<T>& markers() { return fm_.mk; }
  virtual const marker_sort& sorted() const { return fm_.sorted; }
  // The markers this part interpolates (plane index in its planes): [first(), last()).
  virtual int first() const { return 0; }
  virtual int last() const { return fm_.points(); }
  virtual int count() const { return fm_.points(); }  // the lattice's markers
  // U of the markers interpolated here to their owners; the owners' forces to their markers.
  virtual void return_u() {}
  virtual void send_forces() {}
  // v[c][m - first()] of the markers interpolated here to the owners' out[c][q] (q: the owned
  // marker of the point); the owners' w[c][q] to every lattice marker of the point, out[c][m].
  virtual void to_owners(const T* const v[3], T* const out[3]) { copy(v, out); }
  virtual void to_markers(const T* const w[3], T* const out[3]) { copy(w, out); }

 protected:
  fiber_markers<T>& fm_;

 private:
  void copy(const T* const v[3], T* const out[3]) const {
    for (int c = 0; c < 3; ++c) std::copy(v[c], v[c] + fm_.points(), out[c]);
  }
};

// The z-lines of the ADI sweep (50): u (three components) swept along z in place, convected by
// conv (u_z^n); cp, z: two arrays of the lattice's shape for the factors, free during the sweep.
// One part: the lattice's own z-lines, each thread its share of the rows.
template <class T>
class zline_sweep {
 public:
  zline_sweep(const grid_shape& g, bool simd, int threads) : g_(g), simd_(simd), nt_(threads) {}
  virtual ~zline_sweep() = default;
  virtual void sweep(const adi_coeffs<T>& cf, const T* conv, T* const u[3], T* /*cp*/, T* /*z*/) {
    if (line_.empty())  // each thread's scratch, made once
      for (int t = 0; t < nt_; ++t) line_.emplace_back(adi_scratch_size<T>(g_.n));
    const vec_view<T> w{g_, {u[0], u[1], u[2]}};
#pragma omp parallel num_threads(nt_)
    {
      const int t = omp_get_thread_num();
      const auto [o0, o1] = share(g_.n, t, omp_get_num_threads());
      if (simd_)
        simd::adi_sweep(2, cf, conv, w, line_[t].data(), o0, o1);
      else
        ref::adi_sweep(2, cf, conv, w, line_[t].data(), o0, o1);
    }
  }

 protected:
  grid_shape g_;
  bool simd_;
  int nt_;

 private:
  std::vector<aligned_vector<T>> line_;
};

template <class T>
class partition {
 public:
  // The ghost planes a part holds: interpolation's stencils reach one plane below its planes
  // and two above (D.u and G p one each side).
  static constexpr int ghosts_below = 1, ghosts_above = 2;

  explicit partition(int n) : n_(n), k1_(n) {}
  virtual ~partition() = default;
  partition(const partition&) = delete;
  partition& operator=(const partition&) = delete;

  int n() const { return n_; }
  int k0() const { return k0_; }  // this part's planes [k0, k1) (and spectrum rows)
  int k1() const { return k1_; }
  int part() const { return part_; }  // this part, of parts()
  int parts() const { return parts_; }
  bool holds(int k) const { return k0_ <= k && k < k1_; }
  // The arrays' shape: this part's planes and their ghosts (the whole lattice: no ghosts).
  grid_shape shape() const {
    return slab_shape(make_shape<T>(n_), k0_, k1_, ghosts_below, ghosts_above);
  }

  // Ghost planes of nf arrays of shape g: [k0 - below, k0) and [k1, k1 + above).
  virtual void ghosts(const grid_shape& /*g*/, T* const* /*f*/, int /*nf*/, int /*below*/,
                      int /*above*/) {}
  // The spectrum of this part's planes (planes, every row) into its rows of every plane, or
  // back (the whole lattice: the planes are the rows).
  virtual void transpose(spectrum<T>& /*planes*/, spectrum<T>& /*rows*/, bool /*to_rows*/) {}
  // Per-plane values (n of them, each part its planes') to every part.
  virtual void plane_values(std::vector<double>& /*v*/) {}
  // Each v[i]: the largest of every part's.
  virtual void max_over(int* /*v*/, int /*count*/) {}
  // Every part's v, summed in part order.
  virtual double sum_over(double v) { return v; }
  virtual std::unique_ptr<marker_routes<T>> routes(fiber_markers<T>& fm) {
    return std::make_unique<marker_routes<T>>(fm);
  }
  virtual std::unique_ptr<zline_sweep<T>> zlines(const grid_shape& g, bool simd, int threads) {
    return std::make_unique<zline_sweep<T>>(g, simd, threads);
  }
  // Seconds spent in the exchanges of a kind since the start (waits included).
  virtual double seconds(int /*kind*/) const { return 0; }

 protected:
  int n_, k0_ = 0, k1_, part_ = 0, parts_ = 1;
};

}  // namespace ff
