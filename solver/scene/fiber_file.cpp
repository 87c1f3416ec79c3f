// Fibers from CSV (closed, or open with closed = false): header fiber,x,y,z; rows of a fiber
// consecutive and in order.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "solver/scene/setup.hpp"

namespace ff {
namespace {

struct raw_fiber {
  long id;
  std::vector<double> x, y, z;
  std::vector<long> line;  // each point's line in the file
  double length = 0;
};

// file:line: what; a scene's inline points (file "fibers[i].points"): their row, counted from 0
// as every message of the keys counts a list's entries ("fibers[0].points row 2: ...").
[[noreturn]] void bad(const std::string& file, long line, const std::string& what) {
  const bool points = file.size() > 7 && file.compare(file.size() - 7, 7, ".points") == 0;
  throw input_error(file +
                    (points ? " row " + std::to_string(line - 1) : ":" + std::to_string(line)) +
                    ": " + what);
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t\r"), e = item.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : item.substr(b, e - b + 1));
  }
  if (!s.empty() && s.back() == ',') out.push_back("");
  return out;
}

double number(const std::string& s, const std::string& file, long line, const char* col) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (...) {
    used = 0;
  }
  if (s.empty() || used != s.size())
    bad(file, line, std::string("column ") + col + " is not a number: '" + s + "'");
  if (!std::isfinite(v)) bad(file, line, std::string("column ") + col + " is not finite");
  return v;
}

void check_fiber(const raw_fiber& f, const std::string& file, long line, bool closed) {
  const size_t n = f.x.size();
  if (n < (closed ? 3u : 2u))
    bad(file, line,
        "fiber " + std::to_string(f.id) + " has " + std::to_string(n) +
            (n == 1 ? " point" : " points") +
            (closed ? " (a closed fiber needs >= 3)" : " (closed = false needs >= 2)"));
  for (size_t k = 0; k + (closed ? 0 : 1) < n; ++k) {
    const size_t k1 = (k + 1) % n;
    if (f.x[k] == f.x[k1] && f.y[k] == f.y[k1] && f.z[k] == f.z[k1])
      bad(file, f.line[k1],
          "fiber " + std::to_string(f.id) + " repeats point " + std::to_string(k1) +
              (k1 == 0 ? " (the closing segment is implicit: do not repeat the first point)" : ""));
  }
}

// One row (fiber id, point): the checks of a CSV row and of the fiber it ends.
struct rows {
  const std::string& file;
  bool closed;
  std::vector<raw_fiber> fibers;
  std::map<long, bool> seen;

  void add(long id, const double p[3], long line) {
    if (id < 0) bad(file, line, "fiber id must be an integer >= 0");
    const char* col[3] = {"x", "y", "z"};
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(p[c])) bad(file, line, std::string("column ") + col[c] + " is not finite");
    for (int c = 0; c < 3; ++c)  // anywhere: the box is periodic (markers never go this far)
      if (std::abs(p[c]) > 1000) bad(file, line, "point beyond |x|, |y|, |z| <= 1000");
    if (fibers.empty() || fibers.back().id != id) {
      if (seen[id])
        bad(file, line,
            "rows of fiber " + std::to_string(id) +
                " are not consecutive (a fiber's points are its rows one after another)");
      seen[id] = true;
      fibers.push_back({id, {}, {}, {}, {}});
    }
    fibers.back().x.push_back(p[0]), fibers.back().y.push_back(p[1]),
        fibers.back().z.push_back(p[2]), fibers.back().line.push_back(line);
  }
  std::vector<raw_fiber> done(long line) {
    if (fibers.empty()) bad(file, line, "no fibers in the file");
    for (raw_fiber& f : fibers) unwrap(f), check_fiber(f, file, f.line.back(), closed);
    return std::move(fibers);
  }
  // A fiber across the box's seams, its points wrapped into the box or not: each point after
  // the first the periodic image nearest the one before (the fiber's links are its own, wherever
  // the seams fall); a closed fiber must then close within half the box (one that winds around
  // the periodic box is refused).
  void unwrap(raw_fiber& f) const {
    std::vector<double>* c[3] = {&f.x, &f.y, &f.z};
    for (std::size_t k = 1; k < f.x.size(); ++k)
      for (auto* v : c)  // (a point already nearest its predecessor stays as it is, bit for bit)
        if (const double r = std::round((*v)[k] - (*v)[k - 1]); r != 0) (*v)[k] -= r;
    for (auto* v : c)
      if (closed && f.x.size() > 1 && std::abs(v->front() - v->back()) > 0.5)
        bad(file, f.line.back(),
            "fiber " + std::to_string(f.id) +
                " winds around the periodic box (from its last point back to its first is more "
                "than half the box): a closed fiber must close within the box's period");
  }
};

std::vector<raw_fiber> parse(std::istream& in, const std::string& file, bool closed) {
  std::string s;
  long line = 0;
  rows r{file, closed, {}, {}};
  while (std::getline(in, s)) {
    ++line;
    if (line == 1) {
      if (s.rfind("\xEF\xBB\xBF", 0) == 0) s.erase(0, 3);  // a UTF-8 byte-order mark
      if (split(s) != std::vector<std::string>{"fiber", "x", "y", "z"})
        bad(file, 1, "header must be 'fiber,x,y,z'");
      continue;
    }
    if (s.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto cols = split(s);
    if (cols.size() != 4)
      bad(file, line, "expected 4 columns, found " + std::to_string(cols.size()));
    std::size_t used = 0;
    long id = -1;
    try {
      id = std::stol(cols[0], &used);
    } catch (...) {
      used = 0;
    }
    if (cols[0].empty() || used != cols[0].size() || id < 0)
      bad(file, line, "fiber id must be an integer >= 0");
    const double p[3] = {number(cols[1], file, line, "x"), number(cols[2], file, line, "y"),
                         number(cols[3], file, line, "z")};
    r.add(id, p, line);
  }
  return r.done(line);
}

std::vector<group_init> grouped(std::vector<raw_fiber> fibers, const fiber_file_spec& spec);

}  // namespace

std::vector<group_init> read_fiber_file(const fiber_file_spec& spec) {
  const std::string bad = unreadable_file(spec.file, "fiber");
  if (!bad.empty()) throw input_error("fiber file " + bad);
  std::ifstream in(spec.file, std::ios::binary);
  if (!in) throw input_error(spec.file + ": cannot be read");
  return fibers_from(in, spec);
}

std::vector<group_init> read_fiber_text(const std::string& text, const fiber_file_spec& spec) {
  std::istringstream in(text);
  return fibers_from(in, spec);
}

std::vector<group_init> fibers_from(std::istream& in, const fiber_file_spec& spec) {
  return grouped(parse(in, spec.file, spec.closed), spec);
}

// Inline points (a scene's fibers[].points, NumPy arrays from Python): row r is "line" r + 1 of
// the messages, which name spec.file ("fibers[0].points").
std::vector<group_init> fibers_from_points(const fiber_file_spec& spec) {
  rows r{spec.file, spec.closed, {}, {}};
  const std::size_t n = spec.points.size() / 3;
  for (std::size_t i = 0; i < n; ++i)
    r.add(spec.ids.empty() ? 0 : spec.ids[i], &spec.points[3 * i], long(i + 1));
  return grouped(r.done(long(n)), spec);
}

namespace {
std::vector<group_init> grouped(std::vector<raw_fiber> fibers, const fiber_file_spec& spec) {
  std::vector<std::vector<const raw_fiber*>> groups;
  const activation_spec& act = spec.activation;
  const auto phase = [&](const raw_fiber& f) {  // a travelling wave: a group per phase
    const double p = act.phase + f.id * act.phase_per_fiber;
    return p - std::floor(p);
  };
  for (auto& f : fibers) {
    const size_t n = f.x.size();
    for (size_t k = 0; k + (spec.closed ? 0 : 1) < n; ++k) {
      const size_t k1 = (k + 1) % n;
      f.length += std::hypot(f.x[k1] - f.x[k], f.y[k1] - f.y[k], f.z[k1] - f.z[k]);
    }
    bool placed = false;
    for (auto& g : groups)
      if (g[0]->x.size() == n && std::abs(g[0]->length - f.length) <= 1e-3 * g[0]->length &&
          phase(*g[0]) == phase(f)) {
        g.push_back(&f), placed = true;
        break;
      }
    if (!placed) groups.push_back({&f});
  }
  std::vector<group_init> out;
  for (const auto& members : groups) {
    group_init g;
    g.nf = int(members.size()), g.np = int(members[0]->x.size());
    double L = 0;
    for (const auto* f : members) L += f->length / g.nf;
    g.ds = L / (spec.closed ? g.np : g.np - 1);
    g.dq = spec.spacing;
    g.law = {spec.law, spec.stiffness, spec.rest_length};
    g.closed = spec.closed;
    g.bending = spec.bending;
    g.activation = act;
    g.activation.phase = phase(*members[0]);
    for (const auto* f : members) g.ids.push_back(f->id);
    g.x.resize(size_t(g.np) * g.nf), g.y.resize(g.x.size()), g.z.resize(g.x.size());
    for (int l = 0; l < g.nf; ++l)
      for (int k = 0; k < g.np; ++k) {
        const size_t q = size_t(k) * g.nf + l;
        g.x[q] = members[l]->x[k], g.y[q] = members[l]->y[k], g.z[q] = members[l]->z[k];
      }
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace

}  // namespace ff
