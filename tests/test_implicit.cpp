// The implicit coupling (solver/step/implicit.hpp, issue 20), each against an independent truth:
// its Krylov solve against a dense LU of the same system; the energy theorem of backward-Euler
// coupling in the Stokes limit (and the symmetric fluid map it rests on, which convection
// breaks); agreement with the paper's coupling at the paper's dt within the paper's own dt error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

#include "cli_util.hpp"
#include "solver/api/simulation.hpp"
#include "solver/commands/run.hpp"
#include "solver/ranks/ib_solver.hpp"
#include "solver/scene/scene.hpp"
#include "solver/scene/setup.hpp"
#include "test_util.hpp"

namespace {

using ff::simulation;

// A closed ring of np points, radius r about the centre in z = 1/2, bumped 3% by cos 3 theta;
// linear law (k), every point tethered to where it starts (kappa), the fluid viscous.
std::string ring_scene(int grid, int np, double r, double k, double kappa, const char* coupling,
                       bool convection, double offset = 0) {
  std::ostringstream os;
  os.precision(17);
  os << "scene = \"fibers\"\ngrid = " << grid << "\ncoupling = \"" << coupling << "\"\n"
     << "[fluid]\nmu = 1.0\nconvection = " << (convection ? "true" : "false") << "\n"
     << "[[fibers]]\nlaw = \"linear\"\nstiffness = " << k << "\nspacing = 0.03125\npoints = [";
  for (int i = 0; i < np; ++i) {
    const double th = 2 * M_PI * i / np, a = r * (1 + 0.03 * std::cos(3 * th));
    os << (i ? ", " : "") << "[" << 0.5 + a * std::cos(th) << ", " << 0.5 + r * std::sin(th)
       << ", 0.5]";
  }
  os << "]\n[[tethers]]\nstiffness = " << kappa << "\noffset = [" << offset << ", 0.0, 0.0]\n";
  return os.str();
}

struct ring_solver {
  ff::scene sc;
  std::unique_ptr<ff::ib_solver<double>> s;
  ring_solver(const std::string& text, const std::vector<std::string>& sets) {
    sc = ff::scene_from_text(text, "ring.toml", sets);
    s = std::make_unique<ff::ib_solver<double>>(ff::scene_config(sc, true, false),
                                                ff::scene_fibers(sc, false));
  }
};

// The system (I - dt J A S W K) d = b of a step, assembled column by column from its products
// and solved by LU in long double, against the restarted GMRES's d (restart 4 < 48 unknowns: the
// folds and restarts are exercised), at the first step (u^n = 0) and the third (convected).
// Without a preconditioner, and with the linear one (right: the same d); with the paper's
// interaction and with the divergence-free pair.
class ImplicitDense : public ::testing::TestWithParam<std::tuple<const char*, const char*>> {};
INSTANTIATE_TEST_SUITE_P(PreconditionerInteraction, ImplicitDense,
                         ::testing::Combine(::testing::Values("0", "0.25"),
                                            ::testing::Values("paper", "divfree")),
                         [](const auto& i) {
                           return std::string(std::get<0>(i.param)[1] ? "Linear" : "None") + "_" +
                                  std::get<1>(i.param);
                         });
TEST_P(ImplicitDense, KrylovSolveMatchesDenseSolve) {
  const auto [beta, interaction] = GetParam();
  ring_solver r(ring_scene(16, 16, 0.2, 1000, 1e6, "implicit", true),
                {"dt=0.003", "implicit.tol=1e-13", "implicit.rtol=1e-13", "implicit.max_iter=400",
                 "implicit.restart=4", "implicit.guess=false", std::string("implicit.beta=") + beta,
                 std::string("interaction=") + interaction});
  ff::implicit_coupling<double>* im = r.s->coupling();
  ASSERT_NE(im, nullptr);
  std::vector<ff::test::ld> b;
  ff::test::dense M(1);
  double off_identity = 0;
  im->probe = [&](const std::vector<double>& rhs, const auto& apply) {
    const int n = int(rhs.size());
    b.assign(rhs.begin(), rhs.end());
    M = ff::test::dense(n);
    std::vector<double> e(n, 0.0), col;
    off_identity = 0;
    for (int j = 0; j < n; ++j) {
      e[j] = 1, apply(e, col), e[j] = 0;
      for (int i = 0; i < n; ++i) {
        M(i, j) = col[i];
        off_identity = std::max(off_identity, std::abs(col[i] - (i == j)));
      }
    }
  };
  for (int step = 1; step <= 3; ++step) {
    ASSERT_GE(r.s->step(), 0) << step;
    if (step == 2) continue;
    EXPECT_GT(off_identity, 0.1);  // the fluid's part is not negligible
    const std::vector<ff::test::ld> x = ff::test::dense_solve(M, b);
    const std::vector<double>& d = im->correction();
    double err = 0, size = 0;
    for (size_t i = 0; i < x.size(); ++i)
      err = std::max(err, std::abs(double(x[i]) - d[i])),
      size = std::max(size, std::abs(double(x[i])));
    EXPECT_GT(size, 0.0);
    EXPECT_LT(err, 1e-8 * size) << "step " << step << ", " << im->iterations() << " iterations";
  }
}

// The fluid's map J A S (marker velocities from marker forces), recovered from a step's
// products as N = (I - M) (W K)^-1 rho / dt^2, K the linear law's Jacobian (k/ds^2) (z_{k+1} -
// 2 z_k + z_{k-1}) - kappa z_k (independent of X: assembled here by hand, in the markers' order).
// The energy theorem needs N symmetric positive semidefinite: spreading and interpolation
// adjoint at the same X^n, the ADI factors symmetric and commuting with the orthogonal
// projection, hence no convection. Returns max |N - N^T| / max |N|; min x.Nx/|x|^2 into *psd.
double fluid_map_asymmetry(bool convection, double* psd, const char* interaction = "paper") {
  const int np = 12;
  const double k = 1000, kappa = 1e7, dt = 0.003;
  ring_solver r(ring_scene(16, np, 0.2, k, kappa, "implicit", convection),
                {"dt=0.003", "implicit.guess=false", std::string("interaction=") + interaction});
  r.s->step();  // u^n != 0 from the second step on: convection acts
  const int n = 3 * np;
  ff::test::dense M(n);
  r.s->coupling()->probe = [&](const std::vector<double>&, const auto& apply) {
    std::vector<double> e(n, 0.0), col;
    for (int j = 0; j < n; ++j) {
      e[j] = 1, apply(e, col), e[j] = 0;
      for (int i = 0; i < n; ++i) M(i, j) = (i == j) - col[i];
    }
  };
  r.s->step();
  ff::marker_state<double> ms;
  r.s->save_markers(ms);  // ms.point[m]: marker m's point (the order of the step's sort)
  std::vector<int> slot(np);
  for (int m = 0; m < np; ++m) slot[ms.point[m]] = m;
  const double ds = r.s->fibers()[0].ds, dq = r.s->fibers()[0].dq;
  ff::test::dense WK(n);
  for (int p = 0; p < np; ++p)
    for (int c = 0; c < 3; ++c) {
      const int i = c * np + slot[p];
      WK(i, c * np + slot[(p + 1) % np]) += dq * ds * k / (ds * ds);
      WK(i, c * np + slot[(p + np - 1) % np]) += dq * ds * k / (ds * ds);
      WK(i, i) += dq * ds * (-2 * k / (ds * ds) - kappa);
    }
  ff::test::dense N(n);  // N = M (WK)^-1 / dt^2: columns of (WK)^-T M^T, WK symmetric
  for (int i = 0; i < n; ++i) {
    std::vector<ff::test::ld> row(n);
    for (int j = 0; j < n; ++j) row[j] = M(i, j);
    const std::vector<ff::test::ld> x = ff::test::dense_solve(WK, row);  // row of M WK^-1
    for (int j = 0; j < n; ++j) N(i, j) = x[j] / (dt * dt);
  }
  double asym = 0, size = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      asym = std::max(asym, double(std::abs(N(i, j) - N(j, i)))),
      size = std::max(size, double(std::abs(N(i, j))));
  ff::test::rng g(3);
  *psd = INFINITY;
  for (int t = 0; t < 20; ++t) {
    std::vector<ff::test::ld> x(n);
    double xx = 0;
    for (auto& v : x) v = ff::test::uniform(g, -1, 1), xx += double(v * v);
    const std::vector<ff::test::ld> y = ff::test::dense_matvec(N, x);
    double q = 0;
    for (int i = 0; i < n; ++i) q += double(x[i] * y[i]);
    *psd = std::min(*psd, q / xx / size);
  }
  return asym / size;
}

TEST(Implicit, StokesFluidMapIsSymmetricPositiveConvectionIsNot) {
  double psd;
  EXPECT_LT(fluid_map_asymmetry(false, &psd), 1e-9);
  EXPECT_GT(psd, -1e-9);
  EXPECT_GT(fluid_map_asymmetry(true, &psd), 1e-6);  // convection: the theorem's premise fails
}
// The same with the divergence-free pair: its spreading (M and the curl's transpose) and its
// interpolation (the curl of the interpolated potential M u, plus the mean) are adjoint too, so
// its products keep the energy theorem; a product that spread with one pair and interpolated
// with the other would not be symmetric.
TEST(Implicit, StokesFluidMapOfTheDivergenceFreePairIsSymmetricPositive) {
  double psd;
  EXPECT_LT(fluid_map_asymmetry(false, &psd, "divfree"), 1e-9);
  EXPECT_GT(psd, -1e-9);
}

// Total energy (kinetic + the linear links' k dq |dX|^2 / (2 ds) + the tethers' kappa dq ds |X -
// Y|^2 / 2) of the ring.
double ring_energy(simulation& s, const std::vector<double>& y0, double k, double kappa,
                   double offset) {
  const std::vector<double> p = s.points();
  const size_t n = p.size() / 3;
  double L = 0;
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    L += std::hypot(y0[3 * j] - y0[3 * i], y0[3 * j + 1] - y0[3 * i + 1],
                    y0[3 * j + 2] - y0[3 * i + 2]);
  }
  const double ds = L / n, dq = 0.03125;
  double e = s.diagnostics()["kinetic_energy"];
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    double l2 = 0, t2 = 0;
    for (int c = 0; c < 3; ++c)
      l2 += std::pow(p[3 * j + c] - p[3 * i + c], 2),
          t2 += std::pow(p[3 * i + c] - y0[3 * i + c] - (c == 0 ? offset : 0), 2);
    e += k * dq * l2 / (2 * ds) + 0.5 * kappa * dq * ds * t2;
  }
  return e;
}

// The Stokes limit (no convection, mu = 1): a stiff ring, every point tethered (kappa 1e7) to
// an anchor 0.03 h from it, at dt = 0.04, 100 times a dt at which the paper's coupling already
// blows up (4e-4; its limit lies between 3e-4 and 6e-4 here). With the force at X^{n+1} (linear
// law and tethers: the linearized system is the system), the total energy never increases,
// step after step, and most of it is gone in 15 steps.
TEST(Implicit, StokesLimitEnergyNeverIncreases) {
  const double k = 0.01, kappa = 1e7, off = 0.002;
  simulation p = simulation::from_text(ring_scene(16, 40, 0.2, k, kappa, "paper", false, off),
                                       "ring.toml", {"dt=0.0004"}, {});
  EXPECT_THROW(p.step(100), ff::unstable_error);
  simulation s =
      simulation::from_text(ring_scene(16, 40, 0.2, k, kappa, "implicit", false, off), "ring.toml",
                            {"dt=0.04", "implicit.tol=1e-10", "implicit.rtol=1e-10",
                             "implicit.max_iter=1000", "implicit.restart=40"},
                            {});
  const std::vector<double> y0 = s.points();
  const double e0 = ring_energy(s, y0, k, kappa, off);
  double prev = e0, worst = -1;
  for (int i = 0; i < 15; ++i) {
    s.step(1);
    const double e = ring_energy(s, y0, k, kappa, off);
    worst = std::max(worst, (e - prev) / e0);
    prev = e;
  }
  EXPECT_LT(worst, 1e-9);     // never up (to the solve's tolerance)
  EXPECT_LT(prev, 0.2 * e0);  // and it falls
}

std::vector<double> velocity(simulation& s) {
  std::vector<double> u;
  for (int c = 0; c < 3; ++c) {
    const ff::lattice_array a = s.field(c);
    const double* d = static_cast<const double*>(a.data);
    for (int k = 0; k < a.n; ++k)
      for (int j = 0; j < a.n; ++j)
        for (int i = 0; i < a.n; ++i) u.push_back(d[k * a.sz + j * a.sy + i]);
  }
  return u;
}
double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0, n = 0;
  for (size_t i = 0; i < a.size(); ++i) d += (a[i] - b[i]) * (a[i] - b[i]), n += b[i] * b[i];
  return std::sqrt(d / n);
}

// The torus at 32^3 to the comparison time: at the paper's dt the implicit coupling is closer to
// the paper's than the paper's own answer moves when its dt is halved (measured: 8.8% against
// 13.8%; both first order in dt, the first step's impulse dominating).
TEST(Implicit, AgreesWithThePaperAtItsDt) {
  const std::string torus = std::string(FF_SOURCE_DIR) + "/scenes/torus.toml";
  const auto at_T = [&](const std::vector<std::string>& sets, int steps) {
    simulation s = simulation::from_file(torus, sets, {});
    s.step(steps);
    EXPECT_NEAR(s.time(), 0.0107421875, 1e-12);
    return velocity(s);
  };
  const auto pap = at_T({"grid=32"}, 11), half = at_T({"grid=32", "dt=0.00048828125"}, 22);
  const auto imp = at_T({"grid=32", "coupling=implicit"}, 11);
  const double d_imp = rel_diff(imp, pap), d_half = rel_diff(half, pap);
  EXPECT_GT(d_imp, 1e-3);  // a different scheme
  EXPECT_LT(d_imp, 0.8 * d_half);
}

// scenes/torus_implicit.toml at 32^3 and 8 times the paper's dt (several Krylov iterations a
// step, the guess carried from step to step): 1 and 2 threads give the same bits, a restart
// from a checkpoint (which keeps the guess) continues bit for bit, and the outputs name it.
TEST(Implicit, ThreadsRestartAndOutputs) {
  const fs::path d = scratch("implicit_bits");
  const std::string sc = std::string(FF_SOURCE_DIR) +
                         "/scenes/torus_implicit.toml --set grid=32 --set dt=0.0078125 --quiet";
  std::string sum[2];
  for (int t = 1; t <= 2; ++t) {
    const fs::path o = d / ("t" + std::to_string(t));
    const result r =
        run(sc + " --steps 6 --threads " + std::to_string(t) + " --out " + o.string(), d);
    ASSERT_EQ(r.status, 0) << r.err;
    sum[t - 1] = summary(o)["state_checksum"];
  }
  EXPECT_EQ(sum[0], sum[1]);
  const nlohmann::json j = summary(d / "t1");
  EXPECT_EQ(j["coupling"], "implicit");
  EXPECT_EQ(j["beta"], 1.0);  // the implicit coupling's default
  EXPECT_GE(j["krylov_iterations"]["max"].get<int>(), 2);
  std::ifstream csv(d / "t1" / "diagnostics.csv");
  std::string head;
  std::getline(csv, head);
  EXPECT_NE(head.find(",krylov_iters"), std::string::npos);
  const fs::path h = d / "half", re = d / "re";
  ASSERT_EQ(run(sc + " --steps 3 --checkpoint-every 3 --out " + h.string(), d).status, 0);
  const result r = run(
      "--restart " + (h / "checkpoint_3.ck").string() + " --steps 3 --quiet --out " + re.string(),
      d);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(summary(re)["state_checksum"], sum[0]);
  const fs::path f = d / "float";  // and in float (at 4x: at 8x Newton misses float's 1e-4 h)
  ASSERT_EQ(
      run(sc + " --steps 4 --set dt=0.00390625 --precision float --out " + f.string(), d).status,
      0);
}

// A Krylov solve that does not converge is a blow-up: status 3, the reason, the last good state.
TEST(Implicit, NonConvergenceIsABlowUp) {
  const fs::path d = scratch("implicit_fail"), o = d / "o";
  const result r = run(std::string(FF_SOURCE_DIR) +
                           "/scenes/torus_implicit.toml --set grid=32 --set dt=0.0078125 "
                           "--set implicit.max_iter=1 --set implicit.tol=1e-6 --steps 4 --quiet "
                           "--out " +
                           o.string(),
                       d);
  EXPECT_EQ(r.status, 3);
  const nlohmann::json j = summary(o);
  EXPECT_NE(j["message"].get<std::string>().find("Krylov"), std::string::npos);
  EXPECT_EQ(j["failed_step"], 1);
  EXPECT_TRUE(fs::exists(o / "checkpoint_0.ck"));
}

// Bad keys and combinations: status 2, one line.
TEST(Implicit, BadInputIsRefused) {
  const fs::path d = scratch("implicit_bad");
  const std::string torus =
      std::string(FF_SOURCE_DIR) + "/scenes/torus.toml --steps 1 --set grid=16 ";
  for (const std::string& a : {std::string("--set coupling=sideways"),
                               std::string("--set coupling=implicit --set implicit.tol=1.5"),
                               std::string("--set coupling=implicit --set implicit.rtol=1.5"),
                               std::string("--set coupling=implicit --schedule streamed"),
                               std::string("--set coupling=implicit --set implicit.restart=0")}) {
    const result r = run(torus + a + " --out " + (d / "o").string(), d);
    EXPECT_EQ(r.status, 2) << a;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << a << ": " << r.err;
  }
}

}  // namespace
