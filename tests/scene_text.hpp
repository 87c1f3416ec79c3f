// Scenes the tests of several files run, as TOML text.
#pragma once
#include <cmath>
#include <sstream>
#include <string>

namespace ff::test {

// Two rings (in x z planes at y = 0.35 and 0.65, 60 points, slack law at rest) carried in x by
// a uniform body force at 32^3, a source at point 15 of fiber 1 (at (0.3, 0.65, 0.65) at first)
// following it, its return fixed at (0.5, 0.05, 0.05), strength 0.01.
inline std::string following_scene(const std::string& interaction, const std::string& more = "") {
  std::ostringstream os, ids;
  os.precision(17);
  os << "scene = \"fibers\"\ngrid = 32\ninteraction = \"" << interaction << "\"\n[fluid]\nmu = "
     << "0.1\n[fluid.body_force]\namplitude = [400.0, 0.0, 0.0]\n[[fibers]]\nlaw = \"slack\"\n"
     << "stiffness = 1.0\nrest_length = 1.0\nspacing = 0.03\npoints = [";
  for (int f = 0; f < 2; ++f)
    for (int k = 0; k < 60; ++k) {
      const double a = 2 * M_PI * k / 60;
      os << (f + k ? ", " : "") << "[" << 0.3 + 0.15 * std::cos(a) << ", " << 0.35 + 0.3 * f << ", "
         << 0.5 + 0.15 * std::sin(a) << "]";
      ids << (f + k ? ", " : "") << f;
    }
  os << "]\nfiber = [" << ids.str() << "]\n[[sources]]\nfollow = [0, 1, 15]\n"
     << "return_position = [0.5, 0.05, 0.05]\nstrength = 0.01\n"
     << more;
  return os.str();
}

// A sheet of nf open fibers across the periodic y, each a circular arc of radius r and angle
// 2 rad in x-z, np points; slack strings (rest stretch 1.5: no tension), bending kappa.
inline std::string arc_sheet(double kappa, int nf = 64, int np = 20, double r = 0.15) {
  std::ostringstream os, ids;
  os.precision(17);
  os << "scene = \"fibers\"\ngrid = 32\n[fluid]\nmu = 0.02\n[[fibers]]\nclosed = false\n"
     << "law = \"slack\"\nstiffness = 1.0\nrest_length = 1.5\nspacing = " << 1.0 / nf
     << "\nbending = " << kappa << "\npoints = [";
  for (int l = 0; l < nf; ++l)
    for (int k = 0; k < np; ++k) {
      const double a = M_PI / 2 - 1 + 2.0 * k / (np - 1);
      os << (l + k ? ", " : "") << "[" << 0.5 + r * std::cos(a) << ", " << (l + 0.5) / nf << ", "
         << 0.35 + r * std::sin(a) << "]";
      ids << (l + k ? ", " : "") << l;
    }
  os << "]\nfiber = [" << ids.str() << "]\n";
  return os.str();
}

}  // namespace ff::test
