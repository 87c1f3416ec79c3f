// Initial fiber configurations, in double precision, before the solver takes them in.
#pragma once
#include <istream>
#include <string>
#include <vector>

#include "solver/scene/scene.hpp"

namespace ff {

struct group_init {
  int nf = 0, np = 0;
  std::vector<double> x, y, z;  // point k of fiber l at k*nf + l
  tension_law<double> law;
  double ds = 0, dq = 0;  // reference spacing along the fibers and across them (Eq. 11)
  int layer = -1;         // torus: 0 outer layer, 1 inner layer; -1 for other fibers
  int wrap_shift = 0;     // layers: fiber nf (wrapped to 0) is fiber 0 with points shifted by this
  bool closed = true;     // false: open fibers
  double bending = 0;     // open fibers' bending stiffness kappa (0: none)
  activation_spec activation;  // its phase is this group's (fibers of one phase form a group)
  int entry = -1;              // the [[fibers]] table it came from (-1: the torus)
  std::vector<long> ids;       // each fiber's id in its file
  // Tethers (empty: none), per point k*nf + l: kappa, and the anchor's motion (amp x y z, period).
  std::vector<double> kappa, amp, offset, period;
  bool explicit_tethers = false;
};

// The paper's fiber-wound torus at lattice size N: two layers, helical fibers (m, n) of opposite
// pitch, points evenly spaced by arc length, fiber l = fiber 0 turned about the torus axis.
std::vector<group_init> build_torus(const torus_spec& t, int N);

// Closed fibers from a CSV file (header fiber,x,y,z); fibers with the same point count and
// length form one group.
std::vector<group_init> read_fiber_file(const fiber_file_spec& f);
// The same from a stream, or from the file's text (f.file names it in messages).
std::vector<group_init> fibers_from(std::istream& in, const fiber_file_spec& f);
std::vector<group_init> read_fiber_text(const std::string& text, const fiber_file_spec& f);
// The same from f.points and f.ids (a scene's inline points), with the same checks.
std::vector<group_init> fibers_from_points(const fiber_file_spec& f);

// A scene's fibers as built (no relaxation): the torus's layers, or its [[fibers]] tables'
// (files or inline points) with their [[tethers]].
std::vector<group_init> build_fibers(const scene& sc);
// Each following source's point (source_spec::follow) as the solver's group and fiber l;
// input_error where its table has no such fiber or point (build_fibers checks it too).
void find_followed(std::vector<source_spec>& src, const std::vector<group_init>& init);

// The scene's [[tethers]] onto the groups of its fibers; input_error for a fiber or point that
// is not there.
void apply_tethers(const scene& sc, std::vector<group_init>& init);

// Fiber l's part of a layer's volume, times 6 (its quads with fiber l + 1, b: the next fiber's
// points, starting `shift` later when it closes the mesh), and its parts of the bump's fit; a and
// b are a fiber's points as blocks x, y, z of np each.
double fiber_volume6(int np, const double* a, const double* b, int shift);
void fiber_bump(const torus_spec& t, int np, const double* a, double& num, double& den);

// Volume enclosed by a layer's (fiber x point) quad mesh (divergence theorem on its triangles):
// its fibers' parts summed in fiber order.
double layer_volume(const group_init& g, const double* x, const double* y, const double* z, int ld);

// Amplitude of the cos(w phi) mode of the tube radius of a layer about the torus centre line
// (a least-squares fit: its fibers' parts summed in fiber order).
double bump_amplitude(const torus_spec& t, const group_init& g, const double* x, const double* y,
                      const double* z, int ld);

}  // namespace ff
