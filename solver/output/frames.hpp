// Frames of a run for the paper's figures: the velocity and pressure on the three coordinate
// planes through the box centre, and the fiber points, as NumPy .npy files.
#pragma once
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/output/atomic_file.hpp"
#include "solver/output/field.hpp"
#include "solver/output/summary.hpp"
#include "solver/ranks/ib_solver.hpp"

namespace ff {

// An .npy file (format 1.0, little-endian float64, C order) of `shape` from `data`.
void write_npy(const std::filesystem::path& file, const std::vector<int>& shape,
               const double* data);
// Its magic, version and header for `shape`: the data follow (64-byte aligned).
std::string npy_header(const std::vector<int>& shape);

// Reads an .npy file of float64 in C order (as write_npy writes them); its shape into `shape`.
// Throws input_error when the file is not such a file.
std::vector<double> read_npy(const std::filesystem::path& file, std::vector<int>& shape);

// Shape (3, N, N, N): the velocity, [component][z][y][x], without the lattice's padding.
// Written plane by plane (read_plane: under MPI, inside with_planes), never the whole field.
template <class T>
void write_velocity(const std::filesystem::path& file, ib_solver<T>& s) {
  const grid_shape& g = s.shape();
  atomic_file o(file);
  o.put(npy_header({3, g.n, g.n, g.n}));
  std::vector<T> plane(g.sz);
  std::vector<double> rows(size_t(g.n) * g.n);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < g.n; ++k) {
      s.read_plane(c, k, plane.data());
      for (int j = 0; j < g.n; ++j)
        for (int i = 0; i < g.n; ++i) rows[size_t(j) * g.n + i] = double(plane[i + g.sy * j]);
      o.put(rows.data(), rows.size() * sizeof(double));
    }
  o.commit();
}

// Shape (3, 4, N, N): the planes z = c ([a][b] = [y][x]), y = c ([z][x]) and x = c ([z][y]),
// c = N/2 (the box centre), each with the fields u, v, w, p. Each rank takes its planes' rows
// (and plane z = c from its owner) and rank 0, which writes the file, gathers them: what moves is
// what the file holds. A collective call under MPI.
template <class T>
void write_planes(const std::filesystem::path& file, ib_solver<T>& s) {
  const grid_shape& g = s.shape();
  const int n = g.n, c = n / 2;
  std::vector<double> planes(size_t(3) * 4 * n * n);
  const auto at = [&](int plane, int f, int a, int b) -> double& {
    return planes[((size_t(plane) * 4 + f) * n + a) * n + b];
  };
  s.each_own_plane([&](int k, const T* const* q) {  // z = c; y = c, x = c at a = k
    for (int f = 0; f < 4; ++f) {
      for (int a = 0; a < n && k == c; ++a)
        for (int b = 0; b < n; ++b) at(0, f, a, b) = double(q[f][b + g.sy * a]);
      for (int b = 0; b < n; ++b)
        at(1, f, k, b) = double(q[f][b + g.sy * c]), at(2, f, k, b) = double(q[f][c + g.sy * b]);
    }
  });
  if (slabs* w = s.mpi()) {                    // each rank's rows, in rank order, to rank 0
    const auto part = [&](int r, auto&& fn) {  // fn(value's place) in the order they go
      for (int k = w->cut()[r]; k < w->cut()[r + 1]; ++k)
        for (int p = 1; p < 3; ++p)
          for (int f = 0; f < 4; ++f)
            for (int b = 0; b < n; ++b) fn(at(p, f, k, b));
      if (w->owner(c) == r)
        for (int f = 0; f < 4; ++f)
          for (int a = 0; a < n; ++a)
            for (int b = 0; b < n; ++b) fn(at(0, f, a, b));
    };
    std::vector<double> mine, all;
    std::vector<int> counts(w->size(), 0);
    for (int r = 0; r < w->size(); ++r) part(r, [&](double&) { ++counts[r]; });
    part(w->rank(), [&](double& v) { mine.push_back(v); });
    all.resize(w->rank() == 0 ? planes.size() : 0);
    w->gather(mine.data(), mpi_count(mine.size()), all.data(), counts);
    note_heap();
    if (w->rank() != 0) return;
    std::size_t i = 0;
    for (int r = 0; r < w->size(); ++r) part(r, [&](double& v) { v = all[i++]; });
  }
  note_heap();
  write_npy(file, {3, 4, n, n}, planes.data());
}

// Shape (3, points): the fiber points, group after group, point k of fiber l of a group at
// k nf + l, written a group's component at a time (under MPI gathered so to rank 0, which
// writes). Returns the groups' {fibers, points_per_fiber, closed, table, fiber_ids}. A collective
// call under MPI.
template <class T>
nlohmann::json write_fiber_points(const std::filesystem::path& file, ib_solver<T>& s) {
  const std::vector<group_init>& gs = s.group_shapes();
  nlohmann::json groups = nlohmann::json::array();
  int points = 0;
  for (const group_init& g : gs) {
    groups.push_back({{"fibers", g.nf},
                      {"points_per_fiber", g.np},
                      {"closed", g.closed},
                      {"table", g.entry},  // its [[fibers]] table (-1: the torus)
                      {"fiber_ids", g.ids}});
    points += g.nf * g.np;
  }
  std::unique_ptr<atomic_file> o;
  if (io_root()) o = std::make_unique<atomic_file>(file), o->put(npy_header({3, points}));
  std::vector<double> row;
  for (int d = 0; d < 3; ++d)
    for (std::size_t g = 0; g < gs.size(); ++g) {
      const T* x = s.component(int(g), d);  // (collective; rank 0's)
      for (int k = 0; x && k < gs[g].np; ++k) {
        row.assign(x + std::size_t(k) * s.group_ld(int(g)),
                   x + std::size_t(k) * s.group_ld(int(g)) + gs[g].nf);
        o->put(row.data(), row.size() * sizeof(double));
      }
    }
  if (o) o->commit();
  return groups;
}

// A run's frame: DIR/planes_<step>.npy and DIR/fibers_<step>.npy, listed in `index`
// (written out as DIR/index.json by the run). A collective call under MPI; rank 0 writes.
template <class T>
void write_frame(const std::filesystem::path& dir, int step, double t, ib_solver<T>& s,
                 nlohmann::json& index) {
  char tag[16];
  std::snprintf(tag, sizeof tag, "%06d", step);
  const std::string pf = std::string("planes_") + tag + ".npy";
  const std::string ff = std::string("fibers_") + tag + ".npy";
  write_planes(dir / pf, s);
  const nlohmann::json groups = write_fiber_points(dir / ff, s);
  if (!io_root()) return;
  index["groups"] = groups;
  index["frames"].push_back({{"step", step}, {"t", t}, {"planes", pf}, {"fibers", ff}});
}

}  // namespace ff
