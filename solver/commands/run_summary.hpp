// A run's summary.json (private to solver/commands/runner.hpp): its head, what it is and how it
// went (no collective call: said even when a rank has failed), and what was measured of its
// state, its time and each rank's memory and traffic (collective calls under MPI).
#pragma once
#include <omp.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <vector>

namespace ff {
namespace run_detail {

template <class T>
nlohmann::json run_head(const runner<T>& r, const resume_point* rp) {
  const scene& sc = r.sc;
  nlohmann::json j;
  j["scene"] = sc.name, j["kind"] = sc.kind, j["grid"] = sc.grid, j["steps"] = r.steps;
  j["steps_completed"] = r.done, j["dt"] = r.cfg.dt, j["beta"] = r.cfg.beta;
  j["t_end"] = r.done * r.cfg.dt;
  j["rho"] = sc.rho, j["mu"] = sc.mu, j["kernel"] = kernel_name(sc.kernel);
  j["interaction"] = interaction_name(sc.interaction);
  j["coupling"] = coupling_name(sc.coupling), j["convection"] = sc.convection;
  if (sc.coupling == coupling_kind::implicit) {
    const implicit_config& im = sc.implicit;
    j["implicit"] = {{"tol", im.tol},         {"rtol", im.rtol}, {"max_iter", im.max_iter},
                     {"restart", im.restart}, {"beta", im.beta}, {"guess", im.guess}};
    j["krylov_iterations"] = {{"mean", r.krylov_runs ? double(r.krylov_sum) / r.krylov_runs : 0.0},
                              {"max", r.krylov_max}};
  }
  j["threads"] = omp_get_max_threads(), j["kernels"] = r.o.kernels;
  j["schedule"] = r.s.streamed() ? "streamed" : "phases";
  j["ranks"] = r.s.ranks();
  j["version"] = version();
  j["precision"] = sizeof(T) == 8 ? "double" : "float";
  int fibers = 0, points = 0;
  for (const auto& gi : r.init) fibers += gi.nf, points += gi.nf * gi.np;
  j["fibers"] = fibers, j["fiber_points"] = points;
  j["status"] = r.status;
  if (!r.message.empty()) j["message"] = r.message;
  if (r.failed) j["failed_step"] = r.failed;
  if (rp) j["restarted_from"] = r.o.restart, j["first_step"] = r.n0;
  if (!r.checkpoints.empty()) j["checkpoints"] = r.checkpoints;
  if (!r.o.chosen.empty()) j["tolerance_choice"] = r.o.chosen;
  return j;
}

// The state's measures: volumes, energy, divergence, the period, the checksum.
template <class T>
void state_measures(runner<T>& r, nlohmann::json& j) {
  const scene& sc = r.sc;
  j["volume_change"] = nlohmann::json::object();
  if (sc.kind == "torus") {
    const diag_row &a = r.first, &b = r.last;
    j["volume_change"] = {{"outer", rel_change(a.vout, b.vout)},
                          {"inner", rel_change(a.vin, b.vin)},
                          {"between", rel_change(a.vout - a.vin, b.vout - b.vin)}};
    j["volumes_initial"] = {{"outer", a.vout}, {"inner", a.vin}, {"between", a.vout - a.vin}};
    j["stiffness"] = sc.torus.stiffness, j["rest_length"] = sc.torus.rest_length;
  }
  double ke, umax;
  r.s.energy(ke, umax);
  j["max_divergence"] = umax > 0 ? r.s.max_divergence() * r.s.h() / umax : 0.0;
  j["kinetic_energy"] = ke;
  j["newton_iterations_max"] = r.its_max;
  const auto period = sc.kind == "torus" ? estimate_period(r.ts, r.bumps) : std::nullopt;
  j["period"] = period ? nlohmann::json(*period) : nlohmann::json(nullptr);
  if (sc.chamber >= 0) {
    const activation_spec& a = sc.fibers[sc.chamber].activation;
    j["beats"] = beats_of(r.beats, a.period, a.phase);
  }
  j["state_checksum"] = state_checksum(r.s);  // (collective)
}

// Each rank's memory (its peak resident size, its heap's peak, the lattice it allocated, its
// fiber points and markers) and what the steps applied and sent.
template <class T>
void rank_measures(runner<T>& r, nlohmann::json& j, int ran_steps) {
  ib_solver<T>& s = r.s;
  const auto per_rank = [&](double v) {  // every rank's (a collective call under MPI)
    return s.mpi() ? s.mpi()->all_values(v) : std::vector<double>{v};
  };
  const std::vector<double> rss = per_rank(peak_rss_mb());
  note_heap();
  j["peak_rss_mb"] = *std::max_element(rss.begin(), rss.end());  // the largest rank's
  j["peak_rss_mb_per_rank"] = rss;
  // the heap's largest allocation at the noted points (bytes, not a resident size): the
  // lattice, the fibers, and what a restart, a frame or a checkpoint held besides
  j["heap_peak_bytes_per_rank"] = per_rank(double(heap_peak()));
  // allocated for the lattice (not a resident size); the fiber points each rank owns and
  // the markers it holds for its planes at the end
  j["lattice_bytes_per_rank"] = per_rank(double(s.lattice_bytes()));
  j["fiber_points_per_rank"] = per_rank(s.owned_points());
  j["markers_per_rank"] = per_rank(s.lattice_markers());
  const std::vector<double> central = per_rank(double(s.central_bytes()));
  j["central_memory_bytes"] = std::size_t(*std::max_element(central.begin(), central.end()));
  j["operations_per_step"] = operations_per_step(s.operations(), r.ops0, ran_steps);
  if (s.mpi()) {  // this rank's (rank 0's in the file), by exchange
    nlohmann::json b;
    for (int c = 0; c < ex_kinds; ++c)
      b[exchange_name(c)] = (s.mpi()->bytes[c] - r.sent0[c]) / ran_steps;
    j["bytes_sent_per_step"] = b;
  }
}

template <class T>
nlohmann::json run_summary(runner<T>& r, const resume_point* rp) {
  nlohmann::json j = run_head(r, rp);
  const int ran_steps = std::max(1, r.done - r.n0);
  plane_store* st = r.s.store();
  j["store_bytes_read"] = st ? double(st->bytes_read() - r.io0[0]) / ran_steps : 0.0;
  j["store_bytes_written"] = st ? double(st->bytes_written() - r.io0[1]) / ran_steps : 0.0;
  if (st && st->files())
    j["store_ring_planes"] = st->ring(),
    j["store_wait_seconds_per_step"] = (st->wait_seconds() - r.wait0) / ran_steps;
  state_measures(r, j);
  const std::vector<double>& t = r.times;
  j["seconds_per_step"] = {{"median", median(t)},
                           {"min", t.empty() ? 0.0 : *std::min_element(t.begin(), t.end())}};
  j["wall_seconds"] = std::accumulate(t.begin(), t.end(), 0.0);
  rank_measures(r, j, ran_steps);
  nlohmann::json phases;
  const int ran = r.done - r.n0;
  for (int p = 0; p < ph_count; ++p) phases[phase_name(p)] = ran ? r.s.phase_seconds[p] / ran : 0.0;
  j["phase_seconds_per_step"] = phases;
  return j;
}

}  // namespace run_detail
}  // namespace ff
