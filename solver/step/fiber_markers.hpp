// The fiber points in two orders: the groups (fiber index innermost: fiber forces, Newton) and
// the markers (counting-sorted by plane index and row every step: interpolation, spreading by
// plane owners). The markers hold X^n; the groups' X are brought up to date on demand. The points
// are numbered fiber-major (group after group, fiber after fiber, point k innermost); a
// checkpoint names them by their id k nf + l in their group, as the CSV and the outputs do.
#pragma once
#include <omp.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "kernels/newton.hpp"
#include "layout/fibers.hpp"
#include "solver/scene/setup.hpp"
#include "solver/step/markers.hpp"

namespace ff {

// A group of fibers: positions X^n, predictor X0 = X^n + dt U^n, force f*; Newton workspaces,
// one per thread. (The velocities U live in the markers.)
template <class T>
struct fiber_group {
  fiber_block<T> X, X0, f;
  fiber_block<T> d;  // the implicit coupling's last correction (its next guess; else empty)
  tension_law<T> law;
  T ds, dq;
  int offset = 0;  // its first fiber point in the solver's numbering (l * np + k within)
  bool open = false;
  T bending = 0;  // open fibers' bending stiffness kappa (kernels/bending.hpp; 0: none)
  // Contractile: law = the passive law (rest stretch t0) at the activation a of its time.
  activation_spec activation;
  double t0 = 0, a = 0;
  // Tethers (kappa empty: none), per element as X (padding lanes copy the last fiber's): the
  // anchors Y = Y0 + amp sin(2 pi t / period) at the law's time (period empty: fixed anchors).
  aligned_vector<T> kappa;
  fiber_block<T> anchor0, anchor, amp;
  std::vector<double> period;
  bool explicit_tethers = false;
  std::vector<ref::newton_work<T>> work;
  std::vector<simd::newton_work<T>> swork;
};

// What a step hands the next besides the velocity: the markers' positions X^n and order (the
// stable sort starts from it), and each group's last f* (Newton's warm start).
template <class T>
struct marker_state {
  std::vector<T> x, y, z;  // in marker order
  std::vector<int> point;  // the fiber point of each marker
  std::vector<T> f;        // the groups' f*, x y z of each in turn, padding lanes included
};

template <class T>
class fiber_markers {
 public:
  fiber_markers(int n, int threads, bool simd, const std::vector<group_init>& init)
      : n_(n), nt_(threads) {
    for (const auto& gi : init) add_group(gi, simd);
    mk.resize(points_);
    x2_ = y2_ = z2_ = u2_ = mk.x;
    plane2_.resize(points_);
    mpoint_.resize(points_), mpoint2_.resize(points_), pslot_.resize(points_);
    point_of_.resize(points_);
    for (int p = 0; p < points_; ++p) point_of_[id_[p]] = p;
    for (int p = 0; p < points_; ++p) {  // markers start in point order
      const fiber_group<T>& fg = groups[pg_[p]];
      mk.x[p] = fg.X.x[pq_[p]], mk.y[p] = fg.X.y[pq_[p]], mk.z[p] = fg.X.z[pq_[p]];
      mpoint_[p] = pslot_[p] = p;
    }
    sorted.resize(mk.count, n_, nt_);
  }

  // The fiber groups, their positions X^n brought up to date from the markers.
  const std::vector<fiber_group<T>>& fibers() {
    if (stale_) {
      for_markers([&](fiber_group<T>& fg, index_t q, int m) {
        fg.X.x[q] = mk.x[m], fg.X.y[q] = mk.y[m], fg.X.z[q] = mk.z[m];
      });
      for (auto& fg : groups) fg.X.fill_padding();
      stale_ = false;
    }
    return groups;
  }

  // fn(group, its element q, the point's marker m) for every fiber point, in parallel over
  // blocks of rows (points k .. k + 7 of every fiber) of the groups: row by row when the
  // markers are sorted (the group's rows read in cache lines), fiber by fiber within a block
  // when they are fiber-major (fiber_major(): the markers read in cache lines too).
  template <class F>
  void for_points(F&& fn) {
    const int nr = int(rows_.size());
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (int r = 0; r < nr; ++r) {
      fiber_group<T>& fg = groups[rows_[r].group];
      const int k0 = rows_[r].k, k1 = std::min(k0 + row_block, fg.X.np), nf = fg.X.nf;
      const int *slot = pslot_.data() + fg.offset, np = fg.X.np;
      if (fiber_major_)
        for (int l = 0; l < nf; ++l)
          for (int k = k0; k < k1; ++k) fn(fg, index_t(k) * fg.X.ld + l, slot[l * np + k]);
      else
        for (int k = k0; k < k1; ++k)
          for (int l = 0; l < nf; ++l) fn(fg, index_t(k) * fg.X.ld + l, slot[l * np + k]);
    }
  }
  // fn(group, element q, marker m) for every point, in the markers' own order: sorted (each
  // thread its stretch of the marker arrays) or fiber-major (blocks of rows).
  template <class F>
  void for_each(F&& fn) {
    fiber_major_ ? for_points(fn) : for_markers(fn);
  }
  // fn(group, element q, marker m) in marker order: each thread writes its own stretch of the
  // marker arrays (scattered writes from two threads would share cache lines).
  template <class F>
  void for_markers(F&& fn) {
#pragma omp parallel for schedule(static) num_threads(nt_)
    for (int m = 0; m < points_; ++m) {
      const int p = mpoint_[m];
      fn(groups[pg_[p]], pq_[p], m);
    }
  }
  // The markers hold X^n (in their order); every step they are counting-sorted again by plane
  // index K and row J (the paper's sort by plane), ties in point order (the points numbered fiber
  // after fiber, point k innermost: fiber-major): a plane's markers are contiguous, neighbours in
  // the list are neighbours on the lattice, and the order depends on the positions alone (not on
  // the last step's order, nor on how the points are split among threads or the lattice's parts).
  // carry_u: the markers' velocities U follow them (the streamed step interpolated U^n at X^n
  // before this sort, in the last step's pass).
  void sort(T h, bool carry_u = false) {
    const int n = n_;
#pragma omp parallel num_threads(nt_)
    {
      const int t = omp_get_thread_num();
      const auto [s0, s1] = share(points_, t, omp_get_num_threads());
      for (int m = s0; m < s1; ++m) {  // plane K and the key, in the markers' order
        plane2_[m] = ref::plane_index(mk.z[m], h, n);
        sorted.key[m] = sorted.cell(plane2_[m], ref::plane_index(mk.y[m], h, n));
      }
      sorted.count(t, s0, s1);
#pragma omp barrier
#pragma omp single
      sorted.prefix(omp_get_num_threads());
      sorted.place(t, s0, s1);  // stable in the markers' order: sorted.point[new] = old place
#pragma omp barrier
      point_order_ties(s0, s1);
#pragma omp barrier
      for (int m = s0; m < s1; ++m) {  // the same share, now of the new places
        const int o = sorted.point[m], p = mpoint_[o];
        x2_[m] = mk.x[o], y2_[m] = mk.y[o], z2_[m] = mk.z[o];
        mpoint2_[m] = p, pslot_[p] = m, mk.plane[m] = plane2_[o];
      }
      if (carry_u)
        for (int c = 0; c < 3; ++c) {
#pragma omp barrier
          for (int m = s0; m < s1; ++m) u2_[m] = mk.u[c][sorted.point[m]];
#pragma omp barrier
          for (int m = s0; m < s1; ++m) mk.u[c][m] = u2_[m];
#pragma omp barrier
        }
    }
    std::swap(mk.x, x2_), std::swap(mk.y, y2_), std::swap(mk.z, z2_);
    std::swap(mpoint_, mpoint2_);
  }
  // The ties of the stable sort by cell put in point order: within each cell that starts at a
  // place in [s0, s1), an insertion sort of its old places by their points (the last step's
  // order has them so, but for the points that changed cells: about one in six, moved back a
  // few places).
  void point_order_ties(int s0, int s1) {
    const std::vector<int>& b = sorted.begin;
    const int cells = int(b.size()) - 1;
    int* pt = sorted.point.data();
    for (int c = int(std::lower_bound(b.begin(), b.begin() + cells, s0) - b.begin());
         c < cells && b[c] < s1; ++c)
      for (int i = b[c] + 1; i < b[c + 1]; ++i) {
        const int v = pt[i], p = mpoint_[v];
        int j = i - 1;
        for (; j >= b[c] && mpoint_[pt[j]] > p; --j) pt[j + 1] = pt[j];
        pt[j + 1] = v;
      }
  }
  // The markers m0 <= m < m0 + count.
  point_view<T> markers(int m0, int count) const {
    return {mk.x.data() + m0, mk.y.data() + m0, mk.z.data() + m0, count};
  }
  void advance(T dt, int m0, int m1) {  // markers m0 <= m < m1: X^{n+1} = X^n + dt U
    for (int m = m0; m < m1; ++m)
      mk.x[m] += dt * mk.u[0][m], mk.y[m] += dt * mk.u[1][m], mk.z[m] += dt * mk.u[2][m];
    stale_ = true;
  }
  void advance(T dt) {  // in marker order, contiguous; the groups' X follow on demand (fibers())
#pragma omp parallel num_threads(nt_)
    {
      const auto [m0, m1] = share(points_, omp_get_thread_num(), omp_get_num_threads());
      for (int m = m0; m < m1; ++m)
        mk.x[m] += dt * mk.u[0][m], mk.y[m] += dt * mk.u[1][m], mk.z[m] += dt * mk.u[2][m];
    }
    stale_ = true;
  }

  int points() const { return points_; }
  // Point p's marker position (X^n between steps), x y z into v.
  void position(int p, double* v) const {
    const int m = pslot_[p];
    v[0] = double(mk.x[m]), v[1] = double(mk.y[m]), v[2] = double(mk.z[m]);
  }
  // Frees what sort() needs: a part's owned points whose lattice markers are sorted elsewhere
  // (partition.hpp's routes); these markers stay in fiber-major order.
  void drop_sort() {
    for (auto* a : {&x2_, &y2_, &z2_, &u2_}) aligned_vector<T>().swap(*a);
    for (auto* a : {&plane2_, &mpoint2_}) std::vector<int>().swap(*a);
    sorted = marker_sort();
    fiber_major();
  }
  // Marker q becomes point q (X^n moves with it), fiber-major: the markers are read and written
  // in the order they are routed in (marker_exchange), contiguously.
  void fiber_major() {
    for (auto* a : {&mk.x, &mk.y, &mk.z}) {
      const aligned_vector<T> old(a->begin(), a->begin() + points_);
      for (int q = 0; q < points_; ++q) (*a)[q] = old[pslot_[q]];
    }
    for (int q = 0; q < points_; ++q) mpoint_[q] = pslot_[q] = q;
    stale_ = fiber_major_ = true;
  }

  // The state round-trips bit for bit (no allocation once s has been filled).
  void save(marker_state<T>& s) const {
    s.x.assign(mk.x.begin(), mk.x.begin() + points_);
    s.y.assign(mk.y.begin(), mk.y.begin() + points_);
    s.z.assign(mk.z.begin(), mk.z.begin() + points_);
    s.point.resize(points_);
    for (int m = 0; m < points_; ++m) s.point[m] = id_[mpoint_[m]];
    s.f.clear();
    for (const auto& fg : groups)
      for (const auto* a : {&fg.f.x, &fg.f.y, &fg.f.z, &fg.d.x, &fg.d.y, &fg.d.z})
        s.f.insert(s.f.end(), a->begin(), a->end());
  }
  size_t f_size() const {  // f* (and d) of every group
    size_t n = 0;
    for (const auto& fg : groups) n += 3 * (fg.f.x.size() + fg.d.x.size());
    return n;
  }
  void keep_corrections() {  // the implicit coupling: each group's d, zero
    for (auto& fg : groups) fg.d = fiber_block<T>(fg.X.nf, fg.X.np);
  }
  void restore(const marker_state<T>& s) {  // s as save() fills it (sizes checked by the caller)
    std::copy(s.x.begin(), s.x.end(), mk.x.begin());
    std::copy(s.y.begin(), s.y.end(), mk.y.begin());
    std::copy(s.z.begin(), s.z.end(), mk.z.begin());
    for (int m = 0; m < points_; ++m) mpoint_[m] = point_of_[s.point[m]], pslot_[mpoint_[m]] = m;
    auto src = s.f.begin();
    for (auto& fg : groups)
      for (auto* a : {&fg.f.x, &fg.f.y, &fg.f.z, &fg.d.x, &fg.d.y, &fg.d.z})
        std::copy(src, src + a->size(), a->begin()), src += a->size();
    stale_ = true;
  }

  std::vector<fiber_group<T>> groups;
  marker_set<T> mk;
  marker_sort sorted;

 private:
  void add_group(const group_init& gi, bool simd) {
    fiber_group<T> fg = group_of(gi);
    fg.offset = points_;
    for (int l = 0; l < gi.nf; ++l)  // fiber after fiber, point k innermost
      for (int k = 0; k < gi.np; ++k) {
        pg_.push_back(int(groups.size())), pq_.push_back(fg.X.view().at(k, l));
        id_.push_back(points_ + k * gi.nf + l);
      }
    points_ += gi.nf * gi.np;
    for (int k = 0; k < gi.np; k += row_block) rows_.push_back({int(groups.size()), k});
    if (simd)  // only the workspaces of the kernels in use
      fg.swork.resize(nt_);
    else
      fg.work.resize(nt_);
    for (auto& w : fg.swork) w.resize(gi.np);
    for (auto& w : fg.work) w.resize(gi.np);
    groups.push_back(std::move(fg));
  }

 public:
  // A group's positions, laws and tethers from its description (no workspaces).
  static fiber_group<T> group_of(const group_init& gi) {
    fiber_group<T> fg;
    fg.X = fg.X0 = fg.f = fiber_block<T>(gi.nf, gi.np);
    for (int k = 0; k < gi.np; ++k)
      for (int l = 0; l < gi.nf; ++l) {
        const size_t s = size_t(k) * gi.nf + l;
        const index_t d = fg.X.view().at(k, l);
        fg.X.x[d] = T(gi.x[s]), fg.X.y[d] = T(gi.y[s]), fg.X.z[d] = T(gi.z[s]);
      }
    fg.X.fill_padding();
    fg.law = {gi.law.kind, T(gi.law.k), T(gi.law.t0)};
    fg.ds = T(gi.ds), fg.dq = T(gi.dq);
    fg.open = !gi.closed, fg.activation = gi.activation, fg.t0 = gi.law.t0;
    fg.bending = T(gi.bending);
    if (!gi.kappa.empty()) add_tethers(gi, fg);
    fg.explicit_tethers = gi.explicit_tethers;
    return fg;
  }

 private:
  static void add_tethers(const group_init& gi, fiber_group<T>& fg) {
    fg.anchor0 = fg.amp = fiber_block<T>(gi.nf, gi.np);
    fg.kappa.assign(fg.X.x.size(), T(0)), fg.period.assign(fg.X.x.size(), 0.0);
    for (int k = 0; k < gi.np; ++k)
      for (int l = 0; l < fg.X.ld; ++l) {
        const size_t s = size_t(k) * gi.nf + std::min(l, gi.nf - 1);  // padding: the last fiber
        const index_t d = fg.X.view().at(k, l);
        fg.kappa[d] = T(gi.kappa[s]), fg.period[d] = gi.period[s];
        fg.amp.x[d] = T(gi.amp[3 * s]), fg.amp.y[d] = T(gi.amp[3 * s + 1]);
        fg.amp.z[d] = T(gi.amp[3 * s + 2]);
        fg.anchor0.x[d] = T(gi.x[s] + gi.offset[3 * s]);
        fg.anchor0.y[d] = T(gi.y[s] + gi.offset[3 * s + 1]);
        fg.anchor0.z[d] = T(gi.z[s] + gi.offset[3 * s + 2]);
      }
    fg.anchor = fg.anchor0;
    if (std::none_of(fg.period.begin(), fg.period.end(), [](double p) { return p > 0; }))
      fg.period.clear();  // fixed anchors: nothing to move each step
  }
  struct row {
    int group, k;  // points k .. k + row_block - 1 of every fiber of a group
  };
  static constexpr int row_block = 8;  // a cache line of doubles
  int n_, nt_, points_ = 0;
  aligned_vector<T> x2_, y2_, z2_, u2_;  // the markers' positions (a velocity) while re-sorted
  std::vector<int> mpoint_, mpoint2_;    // the fiber point of each marker (and while re-sorted)
  std::vector<int> plane2_;              // the plane indices K while re-sorted (fiber-major)
  std::vector<int> id_, point_of_;       // each point's id (k nf + l in its group), and back
  std::vector<int> pslot_;               // the marker of each fiber point
  bool stale_ = false;                   // the groups' X behind the markers
  bool fiber_major_ = false;             // the markers in fiber-major order (not sorted)
  std::vector<int> pg_;                  // group of each fiber point
  std::vector<index_t> pq_;              // its element in the group's arrays
  std::vector<row> rows_;                // the fiber-point loops' items
};

}  // namespace ff
