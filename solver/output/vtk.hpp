// ParaView frames: the lattice as VTK XML ImageData (.vti: velocity, pressure), the fibers as
// PolyData (.vtp: closed polylines with per-point tension and force), appended raw binary, and
// a .pvd collection of them by time. Lattice node (i, j, k) sits at (i, j, k) h.
#pragma once
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/step/ib.hpp"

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

template <class T>
constexpr const char* vtk_type() {
  return sizeof(T) == 8 ? "Float64" : "Float32";
}

template <class T>
void write_vti(const std::filesystem::path& file, ib_solver<T>& s) {
  const grid_shape& g = s.shape();
  const int n = g.n;
  std::vector<T> vel(size_t(3) * n * n * n), p(size_t(n) * n * n);
  s.each_plane([&](int k, const T* const* u) {
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const size_t q = i + size_t(n) * (j + size_t(n) * k);
        for (int c = 0; c < 3; ++c) vel[3 * q + c] = u[c][i + g.sy * j];
        p[q] = u[3][i + g.sy * j];
      }
  });
  vtk_appended a;
  const std::size_t ov = a.add(vel.data(), vel.size() * sizeof(T));
  const std::size_t op = a.add(p.data(), p.size() * sizeof(T));
  const std::string ext =
      "0 " + std::to_string(n - 1) + " 0 " + std::to_string(n - 1) + " 0 " + std::to_string(n - 1);
  char h[40];
  std::snprintf(h, sizeof h, "%.17g", 1.0 / n);
  const std::string sp = std::string(h) + " " + h + " " + h;
  write_vtk_file(file, "ImageData",
                 "<ImageData WholeExtent=\"" + ext + "\" Origin=\"0 0 0\" Spacing=\"" + sp +
                     "\">\n<Piece Extent=\"" + ext +
                     "\">\n<PointData Vectors=\"velocity\" Scalars=\"pressure\">\n"
                     "<DataArray type=\"" +
                     vtk_type<T>() +
                     "\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"appended\" offset=\"" +
                     std::to_string(ov) + "\"/>\n<DataArray type=\"" + vtk_type<T>() +
                     "\" Name=\"pressure\" format=\"appended\" offset=\"" + std::to_string(op) +
                     "\"/>\n</PointData>\n</Piece>\n</ImageData>\n",
                 a);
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
void write_vtp(const std::filesystem::path& file, ib_solver<T>& s) {
  std::vector<T> xyz, force, tension, activation;
  std::vector<std::int64_t> conn, offs;
  for (const auto& fg : s.fibers()) {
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
  write_vtp(dir / vtp, s);
  index.push_back({{"step", step}, {"t", t}, {"vti", vti}, {"vtp", vtp}});
  finish_pvd(dir, index);
}

}  // namespace ff
