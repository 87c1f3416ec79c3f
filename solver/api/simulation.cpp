// The simulation API: the steps, checks and measurements of `run` (solver/commands/run.cpp),
// without its files, over a solver of either precision.
#include "solver/api/simulation.hpp"

#include <omp.h>

#include <filesystem>
#include <fstream>
#include <mutex>

#include "solver/commands/run.hpp"
#include "solver/output/checkpoint.hpp"
#include "solver/output/checkpoint_read.hpp"
#include "solver/output/diagnostics.hpp"
#include "solver/output/vtk.hpp"

namespace ff {
namespace fs = std::filesystem;

struct simulation::impl {
  scene sc;
  simulation_options o;
  checkpoint_origin from;
  std::vector<group_init> init;
  step_config cfg;
  std::mutex busy;                 // held by a step, a checkpoint or a read of the state
  int n = 0;                       // steps done
  double vout0 = NAN, vin0 = NAN;  // the torus's layer volumes at the first run's start
  virtual ~impl() = default;
  virtual diag_row measure(int its) = 0;
  virtual int advance() = 0;  // one step, the blow-up checks; Newton iterations
  virtual std::string checksum() = 0;
  virtual lattice_array field(int c) = 0;
  virtual void fibers(std::vector<double>* xyz, std::vector<double>* f, std::vector<double>* t,
                      std::vector<double>* w, std::vector<int>* sizes) = 0;
  virtual void write(const std::string& file, const nlohmann::json& header) = 0;
  virtual void read(const resume_point& rp) = 0;
};

namespace {

// A row as diagnostics.csv names its columns (those a scene has: NaN for the torus's where it
// does not apply, as before; the [[fibers]] tables' lengths and areas as fibersI_length, _area).
std::map<std::string, double> as_map(const diag_row& r) {
  std::map<std::string, double> m = {{"step", r.step},
                                     {"t", r.t},
                                     {"kinetic_energy", r.ke},
                                     {"max_div", r.div},
                                     {"vol_outer", r.vout},
                                     {"vol_inner", r.vin},
                                     {"vol_between", r.vout - r.vin},
                                     {"newton_iters", r.its},
                                     {"cfl", r.cfl},
                                     {"bump", r.bump},
                                     {"flux", r.flux},
                                     {"elastic_energy", r.elastic},
                                     {"dissipation", r.dissipation}};
  for (std::size_t i = 0; i < r.length.size(); ++i)
    m["fibers" + std::to_string(i) + "_length"] = r.length[i],
                                     m["fibers" + std::to_string(i) + "_area"] = r.area[i];
  if (!std::isnan(r.inflow))  // (source_power: NaN in a row whose p no step made)
    m["inflow"] = r.inflow, m["outflow"] = r.outflow, m["source_power"] = r.source_power;
  if (!std::isnan(r.load)) m["load_pressure"] = r.load;
  if (!std::isnan(r.chamber_volume))
    m["chamber_volume"] = r.chamber_volume, m["chamber_pressure"] = r.chamber_pressure;
  if (!std::isnan(r.active_power)) m["active_power"] = r.active_power;
  return m;
}

template <class T>
struct solver_of final : simulation::impl {
  std::unique_ptr<ib_solver<T>> s;
  std::unique_ptr<torus_probe<T>> probe;
  typename ib_solver<T>::state good;

  void build() {
    cfg = scene_config(sc, o.kernels == "simd");
    cfg.threads = o.threads;
    s = std::make_unique<ib_solver<T>>(cfg, init);
    probe.reset(new torus_probe<T>{sc, init, {}});
  }
  diag_row measure(int its) override { return measure_row(*s, *probe, cfg, n, its, true); }
  int advance() override {  // as run's advance(): the state before the step is kept
    s->save_state(good, false);
    const int its = s->step();
    const std::string why =
        blow_up_reason(its, its < 0 ? diag_row{} : measure_row(*s, *probe, cfg, n + 1, its, false));
    if (!why.empty()) {
      s->restore_state(good);
      throw unstable_error(why + " at step " + std::to_string(n + 1) +
                           "; the state is the last good one (step " + std::to_string(n) + ")");
    }
    ++n;
    return its;
  }
  std::string checksum() override { return state_checksum(*s); }
  lattice_array field(int c) override {
    const grid_shape& g = s->shape();
    const T* p = c < 3 ? s->velocity().c[c] : s->pressure();
    return {p, g.n, long(g.sy), long(g.sz), int(sizeof(T))};
  }
  void fibers(std::vector<double>* xyz, std::vector<double>* f, std::vector<double>* t,
              std::vector<double>* w, std::vector<int>* sizes) override {
    for (const auto& fg : s->fibers())
      for (int l = 0; l < fg.X.nf; ++l) {
        if (sizes) sizes->push_back(fg.X.np);
        for (int k = 0; k < fg.X.np; ++k) {
          const size_t q = size_t(k) * fg.X.ld + l;
          if (xyz)
            xyz->insert(xyz->end(), {double(fg.X.x[q]), double(fg.X.y[q]), double(fg.X.z[q])});
          if (f) f->insert(f->end(), {double(fg.f.x[q]), double(fg.f.y[q]), double(fg.f.z[q])});
          if (t) t->push_back(double(point_tension(fg, l, k)));
          if (w) w->push_back(double(T(fg.dq * fg.ds)));  // (the spreading's, in T)
        }
      }
  }
  void write(const std::string& file, const nlohmann::json& header) override {
    write_checkpoint<T>(file, header, *s);
  }
  void read(const resume_point& rp) override {
    read_state<T>(*rp.src, rp.header, rp.payload_at, *s);
  }
};

// One call at a time. A step or checkpoint (the GIL released in Python) waits for a read under
// way; a read (the GIL held: it must not wait) during a step is refused, not raced.
struct one_at_a_time {
  std::unique_lock<std::mutex> lock;
  one_at_a_time(std::mutex& m, bool wait) : lock(m, std::defer_lock) {
    if (wait)
      lock.lock();
    else if (!lock.try_lock())
      throw input_error("the simulation is busy in another thread (a step or a checkpoint)");
  }
};

std::unique_ptr<simulation::impl> make(const scene& sc, const simulation_options& o, bool relax) {
  if (o.precision != "double" && o.precision != "float")
    throw input_error("precision must be double or float, got '" + o.precision + "'");
  if (o.kernels != "simd" && o.kernels != "ref")
    throw input_error("kernels must be simd or ref, got '" + o.kernels + "'");
  if (o.threads < 0) throw input_error("threads must be >= 1");
  std::unique_ptr<simulation::impl> p;
  if (o.precision == "float")
    p = std::make_unique<solver_of<float>>();
  else
    p = std::make_unique<solver_of<double>>();
  p->sc = sc, p->o = o, p->from.kernels = o.kernels;
  p->init = scene_fibers(sc, relax);
  check_memory(sc, o.precision == "float" ? 4 : 8, p->init);
  if (o.threads > 0) omp_set_num_threads(o.threads);
  if (o.precision == "float")
    static_cast<solver_of<float>*>(p.get())->build();
  else
    static_cast<solver_of<double>*>(p.get())->build();
  return p;
}

}  // namespace

simulation::simulation(std::unique_ptr<impl> p) : p_(std::move(p)) {
  const diag_row r = p_->measure(0);
  if (std::isnan(p_->vout0)) p_->vout0 = r.vout, p_->vin0 = r.vin;
}
simulation::simulation(simulation&&) noexcept = default;
simulation& simulation::operator=(simulation&&) noexcept = default;
simulation::~simulation() = default;

simulation simulation::from_file(const std::string& path, const std::vector<std::string>& sets,
                                 const simulation_options& o) {
  auto p = make(load_scene(path, sets), o, true);
  p->from.scene_path = path, p->from.fingerprint = file_fingerprint(path), p->from.sets = sets;
  return simulation(std::move(p));
}

simulation simulation::from_text(const std::string& toml, const std::string& path,
                                 const std::vector<std::string>& sets,
                                 const simulation_options& o) {
  auto p = make(scene_from_text(toml, path, sets), o, true);
  p->from.sets = sets;
  return simulation(std::move(p));
}

simulation simulation::restart(const std::string& file, int threads) {
  run_options ro;
  ro.restart = file;
  resume_point rp = open_restart(ro);
  auto p = make(run_scene(ro), {ro.precision, ro.kernels, threads}, false);
  p->from = {ro.scene, rp.header.value("scene_fingerprint", ""), ro.sets, ro.kernels};
  p->read(rp);
  p->n = checkpoint_step(rp.header);
  p->vout0 = initial_volume(rp.header, "outer"), p->vin0 = initial_volume(rp.header, "inner");
  return simulation(std::move(p));
}

std::map<std::string, double> simulation::step(int n, const std::function<bool()>& stop) {
  one_at_a_time g(p_->busy, true);
  if (n < 1) throw input_error("steps must be >= 1, got " + std::to_string(n));
  if (p_->o.threads > 0) omp_set_num_threads(p_->o.threads);
  int its = 0;
  for (int i = 0; i < n; ++i) {
    its = p_->advance();
    if (stop && i + 1 < n && stop()) break;
  }
  return as_map(p_->measure(its));
}

std::map<std::string, double> simulation::diagnostics() {
  one_at_a_time g(p_->busy, false);
  return as_map(p_->measure(0));
}
int simulation::steps_done() const { return p_->n; }
double simulation::time() const { return p_->n * p_->cfg.dt; }
const scene& simulation::scene_of() const { return p_->sc; }
const std::string& simulation::precision() const { return p_->o.precision; }
std::string simulation::state_checksum() {
  one_at_a_time g(p_->busy, false);
  return p_->checksum();
}
lattice_array simulation::field(int c) {
  one_at_a_time g(p_->busy, false);
  if (c < 0 || c > 3) throw input_error("field: component " + std::to_string(c) + " of 0..3");
  return p_->field(c);
}

std::vector<double> simulation::points() {
  one_at_a_time g(p_->busy, false);
  std::vector<double> v;
  p_->fibers(&v, nullptr, nullptr, nullptr, nullptr);
  return v;
}
std::vector<double> simulation::forces() {
  one_at_a_time g(p_->busy, false);
  std::vector<double> v;
  p_->fibers(nullptr, &v, nullptr, nullptr, nullptr);
  return v;
}
std::vector<double> simulation::tensions() {
  one_at_a_time g(p_->busy, false);
  std::vector<double> v;
  p_->fibers(nullptr, nullptr, &v, nullptr, nullptr);
  return v;
}
std::vector<double> simulation::weights() {
  one_at_a_time g(p_->busy, false);
  std::vector<double> v;
  p_->fibers(nullptr, nullptr, nullptr, &v, nullptr);
  return v;
}
std::vector<int> simulation::fiber_sizes() {
  one_at_a_time g(p_->busy, false);
  std::vector<int> v;
  p_->fibers(nullptr, nullptr, nullptr, nullptr, &v);
  return v;
}

void simulation::checkpoint(const std::string& file) {
  one_at_a_time g(p_->busy, true);
  // (the checkpoint holds the scene's text and its fiber files': a restart reads neither)
  p_->write(file, checkpoint_header(p_->sc, p_->cfg, p_->from, p_->n, p_->vout0, p_->vin0));
}

}  // namespace ff
