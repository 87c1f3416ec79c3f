// ParaView frames: the lattice as VTK XML ImageData (.vti: velocity, pressure), the fibers as
// PolyData (.vtp: closed polylines with per-point tension and force), appended raw binary, and
// a .pvd collection of them by time. Lattice node (i, j, k) sits at (i, j, k) h.
#pragma once
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/output/atomic_file.hpp"
#include "solver/output/summary.hpp"
#include "solver/ranks/ib_solver.hpp"

namespace ff {

// The appended-data block: the arrays (kept where they are, not copied), each to be written
// with a UInt64 byte count before it; the XML names them by offset.
struct vtk_appended {
  std::vector<std::pair<const void*, std::size_t>> arrays;
  std::size_t end = 0;                                // the block's size so far
  std::size_t add(const void* p, std::size_t bytes);  // returns the array's offset
};

// Writes DIR/<name> from the XML body (everything inside <VTKFile>) and the appended block.
void write_vtk_file(const std::filesystem::path& file, const std::string& type,
                    const std::string& body, const vtk_appended& a);

// The .pvd of every frame written so far (`index` as write_vtk_frame keeps it).
void finish_pvd(const std::filesystem::path& dir, const nlohmann::json& index);

// "0 n-1 0 n-1 0 n-1", and the spacing h h h.
std::string whole_extent(int n);
std::string spacing(int n);

template <class T>
constexpr const char* vtk_type() {
  return sizeof(T) == 8 ? "Float64" : "Float32";
}

// Nodes z0 <= k <= z1 of the lattice of shape g from planes(fn), which calls fn(k, q) for
// each plane k in turn (q[c]: velocity component c, q[3] the pressure, addressed i + sy j).
template <class T, class Planes>
void write_vti_planes(const std::filesystem::path& file, const grid_shape& g, int z0, int z1,
                      Planes&& planes) {
  const int n = g.n;
  const size_t m = size_t(n) * n * (z1 - z0 + 1);
  std::vector<T> vel(3 * m), p(m);
  planes([&](int k, const T* const* u) {
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const size_t q = i + size_t(n) * (j + size_t(n) * (k - z0));
        for (int c = 0; c < 3; ++c) vel[3 * q + c] = u[c][i + g.sy * j];
        p[q] = u[3][i + g.sy * j];
      }
  });
  note_heap();
  vtk_appended a;
  const std::size_t ov = a.add(vel.data(), vel.size() * sizeof(T));
  const std::size_t op = a.add(p.data(), p.size() * sizeof(T));
  const std::string piece = "0 " + std::to_string(n - 1) + " 0 " + std::to_string(n - 1) + " " +
                            std::to_string(z0) + " " + std::to_string(z1);
  write_vtk_file(file, "ImageData",
                 "<ImageData WholeExtent=\"" + whole_extent(n) + "\" Origin=\"0 0 0\" Spacing=\"" +
                     spacing(n) + "\">\n<Piece Extent=\"" + piece +
                     "\">\n<PointData Vectors=\"velocity\" Scalars=\"pressure\">\n"
                     "<DataArray type=\"" +
                     vtk_type<T>() +
                     "\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"appended\" offset=\"" +
                     std::to_string(ov) + "\"/>\n<DataArray type=\"" + vtk_type<T>() +
                     "\" Name=\"pressure\" format=\"appended\" offset=\"" + std::to_string(op) +
                     "\"/>\n</PointData>\n</Piece>\n</ImageData>\n",
                 a);
}

template <class T>
void write_vti(const std::filesystem::path& file, ib_solver<T>& s) {
  write_vti_planes<T>(file, s.shape(), 0, s.shape().n - 1, [&](auto&& fn) { s.each_plane(fn); });
}

// The tension at point k of fiber l: the mean of sigma over its two links (35) (an open fiber's
// end: its one link).
template <class T>
T point_tension(const fiber_group<T>& fg, int l, int k) {
  const auto& X = fg.X;
  const auto link = [&](int a, int b) {  // sigma of the link a -> b
    const size_t qa = size_t(a) * X.ld + l, qb = size_t(b) * X.ld + l;
    const T dx = X.x[qb] - X.x[qa], dy = X.y[qb] - X.y[qa], dz = X.z[qb] - X.z[qa];
    return fg.law.sigma(std::sqrt(dx * dx + dy * dy + dz * dz) / fg.ds);
  };
  const int prev = (k + X.np - 1) % X.np, next = (k + 1) % X.np;
  if (fg.open && k == 0) return link(k, next);
  if (fg.open && k == X.np - 1) return link(prev, k);
  return T(0.5) * (link(prev, k) + link(k, next));
}

// Point (group, fiber l, point k) is number offset(group) + l np + k: fiber after fiber.
// tension: the mean of sigma over the point's two links (35); force: f* of (44)-(47);
// activation: a(t) of its fiber (0 for passive fibers).
template <class T>
void write_vtp(const std::filesystem::path& file, const std::vector<fiber_group<T>>& groups) {
  std::vector<T> xyz, force, tension, activation;
  std::vector<std::int64_t> conn, offs;
  for (const auto& fg : groups) {
    const auto& X = fg.X;
    for (int l = 0; l < X.nf; ++l) {
      const std::int64_t base = std::int64_t(xyz.size() / 3);
      for (int k = 0; k < X.np; ++k) {
        const size_t q = size_t(k) * X.ld + l;
        xyz.insert(xyz.end(), {X.x[q], X.y[q], X.z[q]});
        force.insert(force.end(), {fg.f.x[q], fg.f.y[q], fg.f.z[q]});
        tension.push_back(point_tension(fg, l, k));
        activation.push_back(T(fg.a));
        conn.push_back(base + k);
      }
      if (!fg.open) conn.push_back(base);  // closed
      offs.push_back(std::int64_t(conn.size()));
    }
  }
  vtk_appended a;
  const std::size_t ox = a.add(xyz.data(), xyz.size() * sizeof(T));
  const std::size_t ot = a.add(tension.data(), tension.size() * sizeof(T));
  const std::size_t of = a.add(force.data(), force.size() * sizeof(T));
  const std::size_t oa = a.add(activation.data(), activation.size() * sizeof(T));
  const std::size_t oc = a.add(conn.data(), conn.size() * 8);
  const std::size_t oo = a.add(offs.data(), offs.size() * 8);
  const auto arr = [&](const char* type, const char* name, int comps, std::size_t off) {
    return std::string("<DataArray type=\"") + type + "\"" +
           (name ? std::string(" Name=\"") + name + "\"" : "") + " NumberOfComponents=\"" +
           std::to_string(comps) + "\" format=\"appended\" offset=\"" + std::to_string(off) +
           "\"/>\n";
  };
  write_vtk_file(file, "PolyData",
                 "<PolyData>\n<Piece NumberOfPoints=\"" + std::to_string(xyz.size() / 3) +
                     "\" NumberOfVerts=\"0\" NumberOfLines=\"" + std::to_string(offs.size()) +
                     "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<Points>\n" +
                     arr(vtk_type<T>(), nullptr, 3, ox) + "</Points>\n" +
                     "<PointData Scalars=\"tension\" Vectors=\"force\">\n" +
                     arr(vtk_type<T>(), "tension", 1, ot) + arr(vtk_type<T>(), "force", 3, of) +
                     arr(vtk_type<T>(), "activation", 1, oa) + "</PointData>\n<Lines>\n" +
                     arr("Int64", "connectivity", 1, oc) + arr("Int64", "offsets", 1, oo) +
                     "</Lines>\n</Piece>\n</PolyData>\n",
                 a);
}

// DIR/frame_<step>.vti and DIR/fibers_<step>.vtp, listed in `index` and in DIR/frames.pvd.
template <class T>
void write_vtk_frame(const std::filesystem::path& dir, int step, double t, ib_solver<T>& s,
                     nlohmann::json& index) {
  char tag[16];
  std::snprintf(tag, sizeof tag, "%06d", step);
  const std::string vti = std::string("frame_") + tag + ".vti",
                    vtp = std::string("fibers_") + tag + ".vtp";
  write_vti(dir / vti, s);
  write_vtp(dir / vtp, s.fibers());
  index.push_back({{"step", step}, {"t", t}, {"vti", vti}, {"vtp", vtp}});
  finish_pvd(dir, index);
}

// Under MPI, every rank (a collective call): DIR/frame_<step>_p<rank>.vti, its planes k0 .. k1
// (the next rank's first plane too: pieces share their boundary nodes) and
// DIR/fibers_<step>_p<rank>.vtp, its own fibers; then rank 0 writes DIR/frame_<step>.pvti and
// DIR/fibers_<step>.pvtp naming them (ParaView's parallel formats) into `index` and frames.pvd.
// No rank holds more of a frame than its own part.
template <class T>
void write_vtk_pieces(const std::filesystem::path& dir, int step, double t, ib_solver<T>& s,
                      nlohmann::json& index) {
  slabs& w = *s.mpi();
  const grid_shape& g = s.shape();
  char tag[16];
  std::snprintf(tag, sizeof tag, "%06d", step);
  const auto name = [&](const char* stem, int r, const char* ext) {
    return std::string(stem) + tag + "_p" + std::to_string(r) + ext;
  };
  s.refresh_ghosts();
  const int z1 = w.rank() + 1 < w.size() ? w.k1() : g.n - 1;
  s.pressure();  // (collective: the divergence-free pair's is made on a read)
  // This rank's piece (a failure ends every rank: solver/ranks/errors.hpp).
  write_vti_planes<T>(dir / name("frame_", w.rank(), ".vti"), g, w.k0(), z1, [&](auto&& fn) {
    std::vector<T> b(4 * g.sz);
    const T* q[4] = {b.data(), b.data() + g.sz, b.data() + 2 * g.sz, b.data() + 3 * g.sz};
    for (int k = w.k0(); k <= z1; ++k) {
      for (int c = 0; c < 4; ++c) s.read_local_plane(c, k, b.data() + c * g.sz);
      fn(k, q);
    }
  });
  if (s.owns_fibers(w.rank())) write_vtp(dir / name("fibers_", w.rank(), ".vtp"), s.own_fibers());
  w.any(false);  // every piece is in place before rank 0 names them
  if (w.rank() != 0) return;
  const std::string vt = vtk_type<T>(), pvti = std::string("frame_") + tag + ".pvti",
                    pvtp = std::string("fibers_") + tag + ".pvtp";
  const std::string head = "<?xml version=\"1.0\"?>\n<VTKFile type=\"";
  const std::string tail =
      "\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  std::string im =
      head + "PImageData" + tail + "<PImageData WholeExtent=\"" + whole_extent(g.n) +
      "\" GhostLevel=\"0\" Origin=\"0 0 0\" Spacing=\"" + spacing(g.n) +
      "\">\n<PPointData Vectors=\"velocity\" Scalars=\"pressure\">\n<PDataArray type=\"" + vt +
      "\" Name=\"velocity\" NumberOfComponents=\"3\"/>\n<PDataArray type=\"" + vt +
      "\" Name=\"pressure\"/>\n</PPointData>\n";
  std::string pd = head + "PPolyData" + tail + "<PPolyData GhostLevel=\"0\">\n" +
                   "<PPointData Scalars=\"tension\" Vectors=\"force\">\n<PDataArray type=\"" + vt +
                   "\" Name=\"tension\"/>\n<PDataArray type=\"" + vt +
                   "\" Name=\"force\" NumberOfComponents=\"3\"/>\n<PDataArray type=\"" + vt +
                   "\" Name=\"activation\"/>\n</PPointData>\n<PPoints>\n<PDataArray type=\"" + vt +
                   "\" NumberOfComponents=\"3\"/>\n</PPoints>\n";
  for (int r = 0; r < w.size(); ++r) {
    const int a = w.cut()[r], b = r + 1 < w.size() ? w.cut()[r + 1] : g.n - 1;
    im += "<Piece Extent=\"0 " + std::to_string(g.n - 1) + " 0 " + std::to_string(g.n - 1) + " " +
          std::to_string(a) + " " + std::to_string(b) + "\" Source=\"" + name("frame_", r, ".vti") +
          "\"/>\n";
    if (s.owns_fibers(r)) pd += "<Piece Source=\"" + name("fibers_", r, ".vtp") + "\"/>\n";
  }
  write_atomically(dir / pvti, im + "</PImageData>\n</VTKFile>\n");
  write_atomically(dir / pvtp, pd + "</PPolyData>\n</VTKFile>\n");
  index.push_back({{"step", step}, {"t", t}, {"vti", pvti}, {"vtp", pvtp}});
  finish_pvd(dir, index);
}

}  // namespace ff
