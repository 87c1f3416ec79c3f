// The Python module fiberflow: a Simulation of a scene file or dict, stepped with the GIL
// released, its velocity and pressure as read-only NumPy views of the solver's arrays.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "solver/api/simulation.hpp"
#include "solver/store/plane_store.hpp"

namespace py = pybind11;
using ff::simulation;

namespace {

// A scene dict as TOML text: scalars, then tables ([a.b]), then arrays of tables ([[fibers]]);
// NumPy arrays as nested lists; floats as their shortest round trip (read back bit for bit).
struct toml_writer {
  std::ostringstream out;

  static std::string key(const std::string& k) {
    bool bare = !k.empty();
    for (char c : k) bare &= std::isalnum((unsigned char)c) || c == '_' || c == '-';
    return bare ? k : quoted(k);
  }
  static std::string quoted(const std::string& s) {
    std::string q = "\"";
    for (unsigned char c : s) {
      if (c == '"' || c == '\\') {
        q += '\\', q += char(c);
      } else if (c < 0x20 || c == 0x7f) {
        char b[8];
        std::snprintf(b, sizeof b, "\\u%04x", c);
        q += b;
      } else {
        q += char(c);
      }
    }
    return q + "\"";
  }
  static std::string value(py::handle v, const std::string& where) {
    if (py::hasattr(v, "tolist") && !py::isinstance<py::list>(v))
      return value(v.attr("tolist")(), where);  // NumPy arrays and scalars
    if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
    if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
    if (py::isinstance<py::float_>(v)) {
      const double d = v.cast<double>();
      if (std::isnan(d)) return "nan";
      if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
      char b[32];
      const auto end = std::to_chars(b, b + sizeof b, d).ptr;  // shortest round trip, no locale
      std::string s(b, end);
      return s.find_first_of(".e") == std::string::npos ? s + ".0" : s;
    }
    if (py::isinstance<py::str>(v)) return quoted(v.cast<std::string>());
    if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
      std::string s = "[";
      for (py::handle e : v) s += (s.size() > 1 ? ", " : "") + value(e, where);
      return s + "]";
    }
    throw ff::input_error("key '" + where + "': a " +
                          py::str(py::type::of(v).attr("__name__")).cast<std::string>() +
                          " is not a scene value");
  }
  static bool table_list(py::handle v) {
    if (!py::isinstance<py::list>(v) && !py::isinstance<py::tuple>(v)) return false;
    bool all = py::len(v) > 0;
    for (py::handle e : v) all &= py::isinstance<py::dict>(e);
    return all;
  }
  void table(const py::dict& d, const std::string& prefix) {
    for (auto [k, v] : d)
      if (!py::isinstance<py::dict>(v) && !table_list(v))
        out << key(py::str(k)) << " = " << value(v, prefix + std::string(py::str(k))) << "\n";
    for (auto [k, v] : d)
      if (py::isinstance<py::dict>(v)) {
        const std::string name = prefix + key(py::str(k));
        out << "[" << name << "]\n";
        table(v.cast<py::dict>(), name + ".");
      }
    for (auto [k, v] : d)
      if (table_list(v))
        for (py::handle e : v) {
          const std::string name = prefix + key(py::str(k));
          out << "[[" << name << "]]\n";
          table(e.cast<py::dict>(), name + ".");
        }
  }
};

std::vector<std::string> sets_of(py::object sets) {
  std::vector<std::string> out;
  if (sets.is_none()) return out;
  if (py::isinstance<py::dict>(sets)) {
    for (auto [k, v] : sets.cast<py::dict>()) {
      std::string s =
          py::isinstance<py::str>(v) ? v.cast<std::string>() : toml_writer::value(v, py::str(k));
      out.push_back(std::string(py::str(k)) + "=" + s);
    }
    return out;
  }
  return sets.cast<std::vector<std::string>>();
}

simulation make(py::object scene, py::object sets, const std::string& precision,
                const std::string& kernels, int threads) {
  const ff::simulation_options o{precision, kernels, threads};
  if (py::isinstance<py::dict>(scene)) {
    toml_writer w;
    w.table(scene.cast<py::dict>(), "");
    return simulation::from_text(w.out.str(), "<dict>", sets_of(sets), o);
  }
  return simulation::from_file(py::str(scene), sets_of(sets), o);
}

// A read-only view of lattice array c (z, y, x; strides in bytes, the rows' and planes' padding
// included); `owner` keeps the simulation alive while the view is.
py::array view(simulation& s, int c, py::object owner) {
  const ff::lattice_array a = s.field(c);
  if (!a.data) throw ff::input_error("the pressure is kept in place by the phases schedule only");
  const py::dtype dt = a.bytes == 8 ? py::dtype::of<double>() : py::dtype::of<float>();
  const py::ssize_t b = a.bytes;
  py::array arr(dt, {py::ssize_t(a.n), py::ssize_t(a.n), py::ssize_t(a.n)},
                {py::ssize_t(a.sz) * b, py::ssize_t(a.sy) * b, b}, a.data, owner);
  arr.attr("setflags")(py::arg("write") = false);
  return arr;
}

py::array_t<double> rows3(const std::vector<double>& v) {
  py::array_t<double> a({py::ssize_t(v.size() / 3), py::ssize_t(3)});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace

PYBIND11_MODULE(fiberflow, m) {
  m.doc() = "fiberflow: the immersed-boundary method of Peskin & McQueen (1989)";
  py::register_exception<ff::input_error>(m, "InputError", PyExc_ValueError);
  py::register_exception<ff::unstable_error>(m, "Unstable", PyExc_RuntimeError);
  py::register_exception<ff::output_error>(m, "OutputError", PyExc_OSError);

  py::class_<simulation>(m, "Simulation")
      .def(py::init(&make), py::arg("scene"), py::arg("set") = py::none(),
           py::arg("precision") = "double", py::arg("kernels") = "simd", py::arg("threads") = 0,
           "A scene file (str or path) or a dict of scene keys; set: --set overrides as a list "
           "of 'key=value' or a dict")
      .def(
          "step",
          [](simulation& s, int n) {
            bool interrupted = false;  // Ctrl-C: after the step under way, KeyboardInterrupt
            std::map<std::string, double> r;
            {
              py::gil_scoped_release free;
              r = s.step(n, [&] {
                py::gil_scoped_acquire held;
                return interrupted = PyErr_CheckSignals() != 0;
              });
            }
            if (interrupted) throw py::error_already_set();
            return r;
          },
          py::arg("n") = 1,
          "n steps (the GIL released); the diagnostics of the last as a dict. Ctrl-C (a "
          "signal's Python handler raising) ends the loop after the step under way, the state "
          "whole at that step")
      .def("diagnostics", &simulation::diagnostics)
      .def("state_checksum", &simulation::state_checksum)
      .def("checkpoint", &simulation::checkpoint, py::arg("file"),
           py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("steps_done", &simulation::steps_done)
      .def_property_readonly("time", &simulation::time)
      .def_property_readonly("precision", &simulation::precision)
      .def_property_readonly("grid", [](const simulation& s) { return s.scene_of().grid; })
      .def_property_readonly("velocity",
                             [](py::object self) {
                               auto& s = self.cast<simulation&>();
                               return py::make_tuple(view(s, 0, self), view(s, 1, self),
                                                     view(s, 2, self));
                             })
      .def_property_readonly(
          "pressure", [](py::object self) { return view(self.cast<simulation&>(), 3, self); })
      .def("points", [](simulation& s) { return rows3(s.points()); })
      .def("forces", [](simulation& s) { return rows3(s.forces()); })
      .def("tensions", [](simulation& s) { return py::array_t<double>(py::cast(s.tensions())); })
      .def("weights", [](simulation& s) { return py::array_t<double>(py::cast(s.weights())); })
      .def("fiber_sizes", &simulation::fiber_sizes);
  m.def(
      "restart",
      [](const std::string& file, int threads) { return simulation::restart(file, threads); },
      py::arg("file"), py::arg("threads") = 0,
      "A simulation from a checkpoint (of fiberflow run or Simulation.checkpoint)");
}
