// The step's partition (solver/step/partition.hpp) over the MPI ranks as z-slabs: rank r is part
// r, its planes the slabs' cut; ghost planes, transposes and per-plane values by slabs.hpp, the
// markers by marker_exchange.hpp, the z-lines by the pipeline of slab_zlines.hpp.
#pragma once
#include <memory>
#include <vector>

#include "solver/ranks/marker_exchange.hpp"
#include "solver/ranks/slab_zlines.hpp"
#include "solver/ranks/slabs.hpp"
#include "solver/step/partition.hpp"

namespace ff {

template <class T>
class slab_partition : public partition<T> {
 public:
  // The ranks of w over an n^3 lattice (w.set_lattice(n) made the cut).
  slab_partition(slabs& w, int n) : partition<T>(n), w_(w) {
    this->k0_ = w.k0(), this->k1_ = w.k1(), this->part_ = w.rank(), this->parts_ = w.size();
  }
  void ghosts(const grid_shape& g, T* const* f, int nf, int below, int above) override {
    w_.ghosts(g, f, nf, below, above);
  }
  void transpose(spectrum<T>& planes, spectrum<T>& rows, bool to_rows) override {
    w_.transpose_spectrum(planes, rows, to_rows);
  }
  void plane_values(std::vector<double>& v) override { w_.gather_plane_values(v); }
  void max_over(int* v, int count) override { w_.max_over(v, count); }
  double sum_over(double v) override {
    double s = 0;
    for (double a : w_.all_values(v)) s += a;
    return s;
  }
  std::unique_ptr<marker_routes<T>> routes(fiber_markers<T>& fm) override {
    return std::make_unique<marker_exchange<T>>(w_, this->n_, fm);
  }
  std::unique_ptr<zline_sweep<T>> zlines(const grid_shape& g, bool simd, int threads) override {
    return std::make_unique<slab_zlines<T>>(w_, g, simd, threads);
  }
  double seconds(int kind) const override { return w_.seconds[kind]; }
  slabs& ranks() const { return w_; }

 private:
  slabs& w_;
};

}  // namespace ff
