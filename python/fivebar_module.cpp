// fivebar._core: the C++ side of the Python module (docs/python.md). The
// Python package (fivebar/__init__.py) checks arguments and defines the
// Controller base class; this file runs scenarios and exposes results.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "controller/controller.hpp"
#include "model/reduced_dynamics.hpp"
#include "report/mechanism_report.hpp"
#include "report/report.hpp"
#include "validation/linkage_scenario.hpp"
#include "validation/mechanism_output.hpp"
#include "validation/output.hpp"
#include "validation/run_directory.hpp"
#include "validation/runner.hpp"
#include "validation/scenario.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace fivebar::python {
namespace {

using validation::PlantRun;
using validation::Result;
using validation::Row;
using validation::Scenario;

/// A Python exception raised inside a controller call, kept (with its
/// traceback) until the run has unwound to the binding.
struct PendingPythonError {
  std::optional<py::error_already_set> error;
};

py::array_t<double> to_array(std::span<const double> v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array_t<double> to_array(const Vec2& v) { return to_array(std::span<const double>(v.data(), 2)); }

/// A controller written in Python (a fivebar.Controller subclass), seen by
/// the plants as any other. The Python object is shared by the clones: the
/// interface asks derivative() and torque() to be pure functions of their
/// arguments, so one instance serves both plants. Every call runs with the
/// GIL held (validate keeps it for a Python controller).
class PythonController final : public controller::Controller {
 public:
  PythonController(py::object obj, std::shared_ptr<PendingPythonError> pending)
      : obj_(std::move(obj)), pending_(std::move(pending)) {
    name_ = py::str(obj_.attr("name"));
    const py::object n = obj_.attr("state_size");
    if (!py::isinstance<py::int_>(n) || n.cast<long>() < 0 || n.cast<long>() > 1000) {
      throw py::value_error("controller.state_size must be an int in [0, 1000], got " + std::string(py::repr(n)));
    }
    state_size_ = n.cast<int>();
    reads_velocity_ = py::bool_(obj_.attr("reads_velocity"));
    time_invariant_ = py::bool_(obj_.attr("time_invariant"));
  }

  std::string name() const override { return name_; }
  int state_size() const override { return state_size_; }
  bool reads_velocity() const override { return reads_velocity_; }
  bool time_invariant() const override { return time_invariant_; }

  void initial_state(const controller::Measurement& y0, std::span<double> xi) const override {
    if (state_size_ == 0) return;
    call_into(xi, "initial_state", [&] { return obj_.attr("initial_state")(to_array(y0.q)); });
  }

  void derivative(double t, std::span<const double> xi, const controller::Measurement& y,
                  std::span<double> dxi) const override {
    if (state_size_ == 0) return;
    call_into(dxi, "derivative",
              [&] { return obj_.attr("derivative")(t, to_array(xi), to_array(y.q), to_array(y.dq)); });
  }

  Vec2 torque(double t, std::span<const double> xi, const controller::Measurement& y) const override {
    Vec2 u;
    call_into(std::span<double>(u.data(), 2), "torque",
              [&] { return obj_.attr("torque")(t, to_array(xi), to_array(y.q), to_array(y.dq)); });
    return u;
  }

  std::unique_ptr<controller::Controller> clone() const override { return std::make_unique<PythonController>(*this); }

 private:
  /// Calls the Python method and copies its result (a sequence of
  /// out.size() finite numbers) into out. A Python exception is kept in
  /// pending_ and the run stopped with a ControllerError.
  template <typename Call>
  void call_into(std::span<double> out, const char* method, Call&& call) const {
    std::string wrong;
    try {
      const py::object r = call();
      const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(r);
      if (!a || a.ndim() != 1 || static_cast<std::size_t>(a.size()) != out.size()) {
        PyErr_Clear();
        wrong = std::string(py::repr(r));
      } else {
        for (std::size_t i = 0; i < out.size(); ++i) out[i] = a.at(static_cast<py::ssize_t>(i));
        return;
      }
    } catch (py::error_already_set& e) {
      pending_->error = std::move(e);
      throw controller::ControllerError("the Python controller '" + name_ + "' raised in " + method + "()");
    }
    throw controller::ControllerError("the Python controller '" + name_ + "'." + method + "() returned " + wrong +
                                      ": expected a sequence of " + std::to_string(out.size()) + " numbers");
  }

  py::object obj_;
  std::shared_ptr<PendingPythonError> pending_;
  std::string name_;
  int state_size_ = 0;
  bool reads_velocity_ = false;
  bool time_invariant_ = false;
};

validation::Plants plants_from(const std::string& which) {
  if (const std::optional<validation::Plants> p = validation::parse_plants(which)) return *p;
  throw py::value_error("plants must be 'both', 'dae' or 'ode', got '" + which + "'");
}

/// Runs s with its own controller (obj None, the GIL released while it
/// integrates) or with a Python controller (the GIL held).
std::shared_ptr<Result> validate(const Scenario& s, const py::object& controller_obj, const std::string& plants,
                                 std::optional<double> timeout) {
  validation::RunOptions options;
  options.plants = plants_from(plants);
  options.timeout_s = timeout;  // checked by the package: None or a positive number
  if (controller_obj.is_none()) {
    // Ctrl-C: Python's handler only runs when Python code runs; poll it from
    // the progress callback (main thread only, at most every 0.1 s)
    std::atomic<bool> interrupt{false};
    bool signalled = false;
    auto last = std::chrono::steady_clock::now();
    options.interrupt = &interrupt;
    options.progress = [&](double, double) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last < std::chrono::milliseconds(100)) return;
      last = now;
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) signalled = true, interrupt.store(true);
    };
    std::shared_ptr<Result> r;
    {
      py::gil_scoped_release release;
      r = std::make_shared<Result>(validation::run_scenario(s, options));
    }
    if (signalled) throw py::error_already_set();
    return r;
  }
  auto pending = std::make_shared<PendingPythonError>();
  const PythonController prototype(controller_obj, pending);
  try {
    return std::make_shared<Result>(validation::run_scenario(s, prototype, options));
  } catch (const controller::ControllerError& e) {
    if (!pending->error) throw;
    if (pending->error->matches(PyExc_KeyboardInterrupt)) {
      pending->error->restore();
      throw py::error_already_set();
    }
    // the controller's exception as the cause of fivebar.ControllerError:
    // Python prints its traceback, then ours
    const py::object error_type = py::module_::import("fivebar._core").attr("ControllerError");
    pending->error->restore();
    py::raise_from(error_type.ptr(), e.what());
    throw py::error_already_set();
  }
}

/// A read-only numpy view of one field of every row, no copy: a run's rows
/// are an array of Row structs (plant/row.hpp: every vector inline, at a
/// fixed offset), so a column is a strided view whose base (the Python
/// object, which keeps its rows alive) owns the memory. A scalar field is
/// one-dimensional, a vector field (rows, width): the width of the rows'
/// field (every row of one plant has the same), empty_width without rows.
template <typename Owner, typename Field>
py::array field_view(const py::object& self, Field Row::*field, py::ssize_t empty_width = 0) {
  const std::vector<Row>& rows = self.cast<const Owner&>().rows;
  const auto n = static_cast<py::ssize_t>(rows.size());
  static const double kNoRows[1] = {0.0};
  const double* first = kNoRows;
  std::vector<py::ssize_t> shape{n};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(sizeof(Row))};
  if constexpr (std::is_same_v<Field, double>) {
    if (n > 0) first = &(rows.front().*field);
  } else {
    py::ssize_t width = empty_width;
    if (n > 0) {
      const auto& f = rows.front().*field;
      width = static_cast<py::ssize_t>(f.size());
      if (width > 0) first = f.data();
    }
    shape.push_back(width);
    strides.push_back(static_cast<py::ssize_t>(sizeof(double)));
  }
  py::array a(py::dtype::of<double>(), shape, strides, first, self);
  a.attr("setflags")("write"_a = false);
  return a;
}

/// The rows' controller or law state (a vector per row): a copy, not a view.
py::array_t<double> state_array(const std::vector<Row>& rows, std::size_t empty_width) {
  const std::size_t n = rows.empty() ? empty_width : rows.front().xi.size();
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(n)});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t k = 0; k < n; ++k) w(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(k)) = rows[i].xi[k];
  }
  return a;
}

/// The five-bar's DAE-only columns: 2 wide in the DAE's rows, empty in the ODE's.
py::ssize_t dae_width(const py::object& self) { return self.cast<const PlantRun&>().plant == "dae" ? 2 : 0; }

py::object json_to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

py::dict check_dict(const validation::Check& c) {
  py::dict d;
  d["name"] = c.name, d["kind"] = c.kind, d["label"] = c.label, d["value"] = c.value, d["limit"] = c.limit;
  d["unit"] = c.unit, d["bound"] = c.at_most ? "at_most" : "at_least", d["plant"] = c.plant, d["status"] = c.status;
  d["note"] = c.note;
  return d;
}

/// One plant's rows of a mechanism run (kept as the run hands each row
/// over; the columns are views, as a PlantRun's).
struct MechanismRows {
  std::string plant, status, reason;
  double t_reached = 0.0;
  /// the columns' widths when there are no rows (nl: the multipliers, nc
  /// in the DAE's rows, 0 in the ODE's; nc: the closure rows)
  py::ssize_t nq = 0, nu = 0, ns = 0, nl = 0, nc = 0;
  std::vector<Row> rows;
  /// max |phi| or max |Phi_q v| of each row (a copy)
  py::array_t<double> closures(double (Row::*of)() const) const {
    py::array_t<double> a(static_cast<py::ssize_t>(rows.size()));
    double* out = a.mutable_data();
    for (const Row& r : rows) *out++ = (r.*of)();
    return a;
  }
};

struct MechanismRunPy {
  validation::MechanismRunResult result;
  nlohmann::json summary;
  std::vector<std::string> coordinates, actuated, law_states;
  MechanismRows dae, ode;
};

py::array_t<double> to_array(const model::VecX& v) { return to_array(std::span<const double>(v.data(), static_cast<std::size_t>(v.size()))); }

/// A mechanism's input law written in Python: a callable u = f(t, q, v), or
/// an object with a state of its own (`state_size`, and the methods
/// initial_state(q, v), derivative(t, xi, q, v) and input(t, xi, q, v);
/// optional `state_names`). The GIL is held by the run that calls it. A
/// Python exception is kept in pending and the run stopped by a
/// model::InputError, as is a return value that is not n finite numbers.
class PythonLaw final : public model::MechanismLaw {
 public:
  PythonLaw(py::object obj, int nu, std::shared_ptr<PendingPythonError> pending)
      : obj_(std::move(obj)), nu_(nu), pending_(std::move(pending)) {
    if (!py::hasattr(obj_, "state_size")) return;  // a plain callable u = f(t, q, v)
    stateful_ = true;
    const py::object size = obj_.attr("state_size");
    if (!py::isinstance<py::int_>(size) || py::isinstance<py::bool_>(size) || size.cast<long>() < 0 || size.cast<long>() > 10000) {
      throw py::value_error("run_mechanism: controller.state_size must be an int in [0, 10000], got " + std::string(py::repr(size)));
    }
    ns_ = size.cast<int>();
    for (const char* method : {"initial_state", "derivative", "input"}) {
      if (!py::hasattr(obj_, method) || !PyCallable_Check(obj_.attr(method).ptr())) {
        throw py::type_error(std::string("run_mechanism: a controller with state_size needs a method ") + method);
      }
    }
    if (py::hasattr(obj_, "state_names")) {
      for (const py::handle n : obj_.attr("state_names")) names_.push_back(py::str(n));
      if (static_cast<int>(names_.size()) != ns_) {
        throw py::value_error("run_mechanism: controller.state_names needs state_size = " + std::to_string(ns_) + " names");
      }
    }
  }
  int state_size() const override { return ns_; }
  std::string state_name(int i) const override {
    return names_.empty() ? model::MechanismLaw::state_name(i) : names_[model::ix(i)];
  }
  void initial_state(const model::VecX& q0, const model::VecX& v0, model::VecX* xi) const override {
    if (ns_ > 0) call(xi, ns_, "initial_state", [&] { return obj_.attr("initial_state")(to_array(q0), to_array(v0)); });
  }
  void input(double t, const model::VecX& xi, const model::VecX& q, const model::VecX& v, model::VecX* u) override {
    if (!stateful_) {
      call(u, nu_, "", [&] { return obj_(t, to_array(q), to_array(v)); });
      return;
    }
    call(u, nu_, "input", [&] { return obj_.attr("input")(t, to_array(xi), to_array(q), to_array(v)); });
  }
  void derivative(double t, const model::VecX& xi, const model::VecX& q, const model::VecX& v, model::VecX* dxi) override {
    if (ns_ > 0) call(dxi, ns_, "derivative", [&] { return obj_.attr("derivative")(t, to_array(xi), to_array(q), to_array(v)); });
  }
  std::unique_ptr<model::MechanismLaw> clone() const override { return std::make_unique<PythonLaw>(*this); }

 private:
  /// n finite numbers from f() into *out, or the run stopped naming the method
  template <class F>
  void call(model::VecX* out, int n, const std::string& method, F&& f) const {
    const std::string who = "the Python controller" + (method.empty() ? std::string() : "'s " + method);
    std::string wrong;
    try {
      const py::object r = f();
      const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(r);
      if (!a || a.ndim() != 1 || a.size() != n) {
        PyErr_Clear();
        wrong = std::string(py::repr(r));
      } else {
        for (int k = 0; k < n; ++k) {
          (*out)(k) = a.at(k);
          if (!std::isfinite((*out)(k))) wrong = std::string(py::repr(r)) + " (not finite)";
        }
        if (wrong.empty()) return;
      }
    } catch (py::error_already_set& e) {
      pending_->error = std::move(e);
      throw model::InputError(who + " raised");
    }
    throw model::InputError(who + " returned " + wrong + ": expected a sequence of " + std::to_string(n) + " finite numbers" +
                            (method == "initial_state" || method == "derivative" ? ", one per state entry" : ", one per actuator"));
  }

  py::object obj_;
  int nu_;
  std::shared_ptr<PendingPythonError> pending_;
  bool stateful_ = false;
  int ns_ = 0;
  std::vector<std::string> names_;
};

/// Raises the input law's failure as fivebar.ControllerError, with the
/// controller's own exception as its cause (or KeyboardInterrupt as it is).
[[noreturn]] void raise_controller_error(const model::InputError& e, PendingPythonError& pending) {
  const py::object error_type = py::module_::import("fivebar._core").attr("ControllerError");
  if (!pending.error) {
    PyErr_SetString(error_type.ptr(), e.what());
    throw py::error_already_set();
  }
  if (pending.error->matches(PyExc_KeyboardInterrupt)) {
    pending.error->restore();
    throw py::error_already_set();
  }
  pending.error->restore();
  py::raise_from(error_type.ptr(), e.what());
  throw py::error_already_set();
}

/// Runs file with the options (the PD law when kp is given, or a Python
/// controller), writing the run directory (with report.html) when out is
/// not empty; the GIL is released while it integrates, unless a Python
/// controller is to be called.
std::shared_ptr<MechanismRunPy> execute_mechanism_run(const validation::MechanismFile& file, validation::MechanismRunOptions o,
                                                      const py::object& controller, const std::string& out, bool force, bool with_report);

std::shared_ptr<MechanismRunPy> run_mechanism(const validation::MechanismFile& file, double t_end, double output_dt, double rtol,
                                              long max_steps, const std::string& formulation, const std::optional<std::vector<double>>& kp,
                                              const std::optional<std::vector<double>>& kd,
                                              const std::optional<std::vector<double>>& target, bool gravity,
                                              const std::optional<py::dict>& compensator, const std::optional<py::dict>& requirements,
                                              const std::shared_ptr<validation::MechanismFile>& controller_model,
                                              const py::object& controller,
                                              const std::string& out, bool force, bool with_report, const std::string& plants,
                                              std::optional<double> timeout, const std::string& stepper) {
  validation::MechanismRunOptions o;
  if (!stepper.empty()) {
    try {
      o.ode_stepper = ode::parse_dense_stepper(stepper);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(std::string("run_mechanism: stepper: ") + e.what());
    }
  }
  o.plants = plants_from(plants);
  o.timeout_s = timeout;
  if (controller_model) o.controller_model = controller_model->mechanism;
  o.t_end = t_end, o.output_dt = output_dt, o.rtol = rtol, o.max_steps = max_steps;
  o.formulation = dae::parse_formulation(formulation);
  if (compensator) {
    if (kp || kd || gravity) throw py::value_error("run_mechanism: the compensator is a law of its own: not with kp, kd or gravity");
    if (!target) throw py::value_error("run_mechanism: compensator needs its set point: target, one per actuated coordinate");
    validation::MechanismCompensatorSpec c;
    c.target = *target;
    for (const auto& [key, value] : *compensator) {
      const std::string name = py::str(key);
      double* field = name == "L" ? &c.gains.L : name == "a" ? &c.gains.a : name == "b" ? &c.gains.b : name == "c1" ? &c.gains.c1 : nullptr;
      if (field == nullptr) throw py::value_error("run_mechanism: compensator has no gain '" + name + "': expected L, a, b or c1");
      *field = value.cast<double>();
    }
    o.compensator = c;
  } else if (kp || kd || target) {
    o.pd = validation::MechanismPd{kp.value_or(std::vector<double>{}), kd.value_or(std::vector<double>{}),
                                   target.value_or(std::vector<double>{}), gravity};
  }
  for (const auto& [key, value] : requirements.value_or(py::dict())) {
    const std::string name = py::str(key);
    std::optional<double>* field = name == "settle_within" ? &o.requirements.settle_within
                                   : name == "final_error" ? &o.requirements.final_error
                                   : name == "max_input"   ? &o.requirements.max_input
                                                           : nullptr;
    if (field == nullptr) {
      throw py::value_error("run_mechanism: requirements has no '" + name + "': expected settle_within, final_error or max_input");
    }
    *field = value.cast<double>();
  }
  if (gravity && !o.pd) throw py::value_error("run_mechanism: gravity=True needs the PD law it adds to: kp, kd and target");
  return execute_mechanism_run(file, o, controller, out, force, with_report);
}

/// A linkage scenario's run (validation/linkage_scenario.hpp), written into
/// out when it is not empty.
std::shared_ptr<MechanismRunPy> run_linkage_scenario(const std::string& path, const std::string& out, bool force, bool with_report) {
  const validation::LinkageScenario s = validation::parse_linkage_scenario_file(path);
  return execute_mechanism_run(s.mechanism, s.options, py::none(), out, force, with_report);
}

/// The run of file with the options (and a Python controller unless it is
/// None), its rows collected, written into out when it is not empty; the
/// GIL is released while it integrates, unless a Python controller is to
/// be called.
std::shared_ptr<MechanismRunPy> execute_mechanism_run(const validation::MechanismFile& file, validation::MechanismRunOptions o,
                                                      const py::object& controller, const std::string& out, bool force, bool with_report) {
  auto r = std::make_shared<MechanismRunPy>();
  const model::PlanarLinkage& m = *file.mechanism;
  r->coordinates = m.coordinate_names();
  for (int k = 0; k < m.nu(); ++k) r->actuated.push_back(m.coordinate_names()[model::ix(m.independent()[model::ix(k)])]);
  for (MechanismRows* rows : {&r->dae, &r->ode}) rows->nq = m.nq(), rows->nu = m.nu(), rows->nc = m.nc();
  r->dae.nl = m.nc();
  r->dae.plant = "dae", r->ode.plant = "ode";
  // Ctrl-C while the GIL is released (a law of fivebar's own): Python's
  // handler runs only when Python code runs; poll it from the rows (at most
  // every 0.1 s), and both plants stop at their next step (validate's way)
  std::atomic<bool> interrupt{false};
  bool signalled = false;
  auto last_poll = std::chrono::steady_clock::now();
  if (controller.is_none()) o.interrupt = &interrupt;
  auto collect = [&](const std::string& plant, const validation::Row& row) {
    (plant == "dae" ? r->dae : r->ode).rows.push_back(row);
    if (!o.interrupt) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_poll < std::chrono::milliseconds(100)) return;
    last_poll = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) signalled = true, interrupt.store(true);
  };
  auto pending = std::make_shared<PendingPythonError>();
  if (!controller.is_none()) {
    if (o.pd || o.compensator) throw py::value_error("run_mechanism: give either controller, or kp, kd and target, or compensator");
    o.law = std::make_shared<PythonLaw>(controller, m.nu(), pending);
  }
  if (const auto law = validation::make_mechanism_law(file, o)) {
    for (int k = 0; k < law->state_size(); ++k) r->law_states.push_back(law->state_name(k));
  }
  for (MechanismRows* rows : {&r->dae, &r->ode}) rows->ns = static_cast<py::ssize_t>(r->law_states.size());
  try {
    std::optional<py::gil_scoped_release> release;
    if (controller.is_none()) release.emplace();
    if (out.empty()) {
      validation::validate_mechanism_run(file, o);
      r->result = validation::run_mechanism(file, o, collect);
      r->summary = validation::make_mechanism_summary(file, o, r->result);
    } else {
      auto finish = [&](const std::filesystem::path& staging) {
        if (with_report && !signalled) report::write_mechanism_report(staging);
      };
      validation::MechanismOutputs written = validation::write_mechanism_run(file, o, out, force, finish, collect);
      r->result = std::move(written.result);
      r->summary = std::move(written.summary);
    }
  } catch (const model::InputError& e) {
    raise_controller_error(e, *pending);
  }
  // the KeyboardInterrupt, after the files of the run so far (with out=) are in place
  if (signalled) throw py::error_already_set();
  r->dae.status = r->result.dae_status, r->dae.reason = r->result.dae_reason, r->dae.t_reached = r->result.dae_t;
  r->ode.status = r->result.ode_status, r->ode.reason = r->result.ode_reason, r->ode.t_reached = r->result.ode_t;
  return r;
}

}  // namespace
}  // namespace fivebar::python

PYBIND11_MODULE(_core, m) {
  using namespace fivebar;
  using namespace fivebar::python;
  m.doc() = "fivebar's C++ core: scenarios, runs on both plants, results (see the fivebar package)";
  m.attr("__version__") = FIVEBAR_VERSION;

  static py::exception<controller::ControllerError> controller_error(m, "ControllerError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const validation::ScenarioError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const validation::OutputExistsError& e) {
      PyErr_SetString(PyExc_FileExistsError, e.what());
    } catch (const validation::OutputDirError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const validation::WriteError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const controller::ControllerError& e) {
      PyErr_SetString(controller_error.ptr(), e.what());
    }
  });

  py::class_<validation::Scenario>(m, "Scenario", R"(A scenario: Scenario(spec=None, **keys) with the keys of a scenario
file (docs/scenarios.md) as a dict and/or keyword arguments, e.g.
Scenario(initial={"q_deg": [90, 100]}, target={"q_deg": [150, 160]},
controller={"type": "pd_gravity"}). Checked as a file is: ValueError
names the key that is wrong.)")
      .def(py::init([](const py::object& spec, const py::kwargs& keys) {
             const py::object text = py::module_::import("fivebar").attr("_scenario_json")(spec, keys);
             try {
               return validation::parse_scenario_text(text.cast<std::string>(), "Scenario(...)");
             } catch (const validation::ScenarioError& e) {
               // one line of JSON: its line and column mean nothing to the caller
               std::string message = e.what();
               const std::string head = "Scenario(...):";
               if (const auto at = message.find(": ", head.size()); message.rfind(head, 0) == 0 && at != std::string::npos) {
                 message = "Scenario: " + message.substr(at + 2);
               }
               throw py::value_error(message);
             }
           }),
           "spec"_a = py::none())
      .def_readwrite("name", &Scenario::name)
      .def_readonly("source", &Scenario::source)
      .def_property(
          "q0", [](const Scenario& s) { return to_array(s.q0); },
          [](Scenario& s, const Vec2& v) { s.q0 = v; }, "q(0) [rad]")
      .def_property(
          "dq0", [](const Scenario& s) { return to_array(s.dq0); },
          [](Scenario& s, const Vec2& v) { s.dq0 = v; }, "dq(0) [rad/s]")
      .def_property(
          "target", [](const Scenario& s) { return to_array(s.target); },
          [](Scenario& s, const Vec2& v) { s.target = v; }, "set point [rad]")
      .def_readwrite("t_end", &Scenario::t_end, "[s]")
      .def_readwrite("output_dt", &Scenario::output_dt, "[s]")
      .def_property(
          "rtol", [](const Scenario& s) { return py::make_tuple(s.dae.rtol, s.ode.rtol); },
          [](Scenario& s, double rtol) { s.dae.rtol = rtol, s.ode.rtol = rtol; },
          "relative tolerance of (DAE, ODE); assign one number for both")
      .def(
          "gravity", [](const Scenario& s, const Vec2& q) { return to_array(model::calc_reduced_gravity(s.robot, q)); },
          "q"_a, "g(q), the reduced gravity torque (18) of the scenario's robot at actuated angles q [rad], in N m")
      .def_property_readonly("controller_type", [](const Scenario& s) { return s.controller.type; })
      .def("__repr__", [](const Scenario& s) {
        return "<fivebar.Scenario '" + s.name + "' from " + s.source + ", controller " + s.controller.type + ">";
      });

  m.def("_parse_scenario_text", &validation::parse_scenario_text, "text"_a, "source"_a);
  m.def("_load_scenario", &validation::parse_scenario_file, "path"_a);
  m.def("_validate", &validate, "scenario"_a, "controller"_a, "plants"_a, "timeout"_a);

  py::class_<validation::MechanismFile, std::shared_ptr<validation::MechanismFile>>(m, "Mechanism",
                                                                                   "A mechanism file read and assembled (docs/mechanisms.md)")
      .def_readonly("source", &validation::MechanismFile::source)
      .def_readonly("singularity_threshold", &validation::MechanismFile::singularity_threshold)
      .def_property_readonly("nq", [](const validation::MechanismFile& f) { return f.mechanism->nq(); })
      .def_property_readonly("nc", [](const validation::MechanismFile& f) { return f.mechanism->nc(); })
      .def_property_readonly("nu", [](const validation::MechanismFile& f) { return f.mechanism->nu(); })
      .def_property_readonly("coordinates", [](const validation::MechanismFile& f) { return f.mechanism->coordinate_names(); })
      .def_property_readonly("configuration", [](const validation::MechanismFile& f) {
        return to_array(std::span<const double>(f.configuration.data(), static_cast<std::size_t>(f.configuration.size())));
      })
      .def_property_readonly("description", [](const validation::MechanismFile& f) { return json_to_python(validation::describe_mechanism(f)); })
      .def("__repr__", [](const validation::MechanismFile& f) {
        return "<fivebar.Mechanism '" + f.source + "': " + std::to_string(f.mechanism->nq()) + " coordinates, " +
               std::to_string(f.mechanism->nc()) + " closure equations, " + std::to_string(f.mechanism->nu()) + " actuators>";
      });
  m.def("_load_mechanism", [](const std::string& path) { return std::make_shared<validation::MechanismFile>(validation::parse_mechanism_file(path)); },
        "path"_a);
  m.def("_parse_mechanism_text", [](const std::string& text, const std::string& source) {
    return std::make_shared<validation::MechanismFile>(validation::parse_mechanism_text(text, source));
  }, "text"_a, "source"_a);
  m.def("_run_mechanism", &run_mechanism, "mechanism"_a, "t_end"_a, "output_dt"_a, "rtol"_a, "max_steps"_a, "formulation"_a, "kp"_a, "kd"_a, "target"_a,
        "gravity"_a, "compensator"_a, "requirements"_a, "controller_model"_a, "controller"_a, "out"_a, "force"_a, "report"_a,
        "plants"_a, "timeout"_a, "stepper"_a);
  m.def("_run_linkage_scenario", &run_linkage_scenario, "path"_a, "out"_a, "force"_a, "report"_a);

  py::class_<MechanismRows>(m, "MechanismPlantRun")
      .def_readonly("plant", &MechanismRows::plant)
      .def_readonly("status", &MechanismRows::status)
      .def_readonly("reason", &MechanismRows::reason)
      .def_readonly("t_reached", &MechanismRows::t_reached)
      .def_property_readonly("row_count", [](const MechanismRows& r) { return r.rows.size(); })
      .def_property_readonly("t", [](const py::object& self) { return field_view<MechanismRows>(self, &Row::t); })
      .def_property_readonly("q", [](const py::object& self) {
        return field_view<MechanismRows>(self, &Row::q, self.cast<const MechanismRows&>().nq);
      })
      .def_property_readonly("v", [](const py::object& self) {
        return field_view<MechanismRows>(self, &Row::dq, self.cast<const MechanismRows&>().nq);
      })
      .def_property_readonly("u", [](const py::object& self) {
        return field_view<MechanismRows>(self, &Row::u, self.cast<const MechanismRows&>().nu);
      })
      .def_property_readonly("xi", [](const MechanismRows& r) { return state_array(r.rows, static_cast<std::size_t>(r.ns)); },
                             "the input law's state per row (rows x MechanismRun.law_states), e.g. the compensator's observer")
      .def_property_readonly("energy", [](const py::object& self) { return field_view<MechanismRows>(self, &Row::energy); })
      .def_property_readonly("kinetic", [](const py::object& self) { return field_view<MechanismRows>(self, &Row::kinetic); })
      .def_property_readonly("work", [](const py::object& self) { return field_view<MechanismRows>(self, &Row::work); })
      .def_property_readonly("margin", [](const py::object& self) { return field_view<MechanismRows>(self, &Row::margin); },
                             "the singularity measure at each row's q")
      .def_property_readonly("phi", [](const py::object& self) {
        return field_view<MechanismRows>(self, &Row::phi, self.cast<const MechanismRows&>().nc);
      }, "the closure residual phi(q) per row (rows x nc)")
      .def_property_readonly("dphi", [](const py::object& self) {
        return field_view<MechanismRows>(self, &Row::dphi, self.cast<const MechanismRows&>().nc);
      }, "the velocity residual Phi_q v per row (rows x nc)")
      .def_property_readonly("closure", [](const MechanismRows& r) { return r.closures(&Row::closure); })
      .def_property_readonly("velocity_closure", [](const MechanismRows& r) { return r.closures(&Row::velocity_closure); })
      .def_property_readonly("lam", [](const py::object& self) {
        // (n, nc) for the DAE, (n, 0) for the ODE: always two-dimensional
        return field_view<MechanismRows>(self, &Row::lambda, self.cast<const MechanismRows&>().nl);
      })
      .def("__repr__", [](const MechanismRows& r) {
        return "<fivebar.MechanismPlantRun " + r.plant + ": " + r.status + ", " + std::to_string(r.rows.size()) + " rows>";
      });

  py::class_<MechanismRunPy, std::shared_ptr<MechanismRunPy>>(m, "MechanismRun")
      .def_property_readonly("verdict", [](const MechanismRunPy& r) { return r.result.verdict; })
      .def_property_readonly("controller_verdict", [](const MechanismRunPy& r) { return r.result.controller_verdict; },
                             "none (no requirements), pass, fail or not_checked")
      .def_readonly("coordinates", &MechanismRunPy::coordinates)
      .def_readonly("actuated", &MechanismRunPy::actuated)
      .def_readonly("law_states", &MechanismRunPy::law_states)
      .def_property_readonly("dae", [](const MechanismRunPy& r) -> const MechanismRows& { return r.dae; }, py::return_value_policy::reference_internal)
      .def_property_readonly("ode", [](const MechanismRunPy& r) -> const MechanismRows& { return r.ode; }, py::return_value_policy::reference_internal)
      .def_property_readonly("checks", [](const MechanismRunPy& r) { return json_to_python(r.summary.at("checks")); })
      .def_property_readonly("failed_checks", [](const MechanismRunPy& r) {
        nlohmann::json failed = nlohmann::json::array();
        for (const nlohmann::json& c : r.summary.at("checks")) {
          if (c.at("status") == "fail") failed.push_back(c);
        }
        return json_to_python(failed);
      })
      .def_property_readonly("summary", [](const MechanismRunPy& r) { return json_to_python(r.summary); }, "summary.json's content, as a dict")
      .def("__repr__", [](const MechanismRunPy& r) {
        return "<fivebar.MechanismRun '" + r.summary.value("file", std::string()) + "': " + r.result.verdict + ">";
      });

  py::class_<PlantRun>(m, "PlantRun")
      .def_readonly("plant", &PlantRun::plant)
      .def_readonly("method", &PlantRun::method)
      .def_readonly("status", &PlantRun::status)
      .def_readonly("reason", &PlantRun::reason)
      .def_readonly("t_reached", &PlantRun::t_reached)
      .def_readonly("row_count", &PlantRun::row_count)
      .def_property_readonly("t", [](const py::object& self) { return field_view<PlantRun>(self, &Row::t); })
      .def_property_readonly("q", [](const py::object& self) { return field_view<PlantRun>(self, &Row::q, 4); })
      .def_property_readonly("dq", [](const py::object& self) { return field_view<PlantRun>(self, &Row::dq, 4); })
      .def_property_readonly("u", [](const py::object& self) { return field_view<PlantRun>(self, &Row::u, 2); })
      .def_property_readonly("lam", [](const py::object& self) { return field_view<PlantRun>(self, &Row::lambda, dae_width(self)); })
      .def_property_readonly("phi", [](const py::object& self) { return field_view<PlantRun>(self, &Row::phi, dae_width(self)); })
      .def_property_readonly("dphi", [](const py::object& self) { return field_view<PlantRun>(self, &Row::dphi, dae_width(self)); })
      .def_property_readonly("energy", [](const py::object& self) { return field_view<PlantRun>(self, &Row::energy); })
      .def_property_readonly("work", [](const py::object& self) { return field_view<PlantRun>(self, &Row::work); })
      .def_property_readonly("margin", [](const py::object& self) { return field_view<PlantRun>(self, &Row::margin); })
      .def_property_readonly("xi", [](const PlantRun& run) { return state_array(run.rows, 0); })
      .def_property_readonly("stats", [](const PlantRun& p) {
        py::dict d;
        d["steps"] = p.stats.steps, d["rhs_evals"] = p.stats.rhs_evals, d["jacobian_evals"] = p.stats.jacobian_evals;
        d["error_test_failures"] = p.stats.error_test_failures, d["nonlinear_failures"] = p.stats.nonlinear_failures;
        d["wall_time_s"] = p.stats.wall_time_s;
        return d;
      })
      .def("__repr__", [](const PlantRun& p) {
        return "<fivebar.PlantRun " + p.plant + " (" + p.method + "): " + p.status + ", " + std::to_string(p.rows.size()) + " rows>";
      });

  py::class_<Result, std::shared_ptr<Result>>(m, "Result")
      .def_readonly("verdict", &Result::verdict)
      .def_readonly("simulation_verdict", &Result::simulation_verdict)
      .def_readonly("controller_verdict", &Result::controller_verdict)
      .def_readonly("complete", &Result::complete)
      .def_readonly("scenario", &Result::scenario)
      .def_readonly("state_names", &Result::state_names)
      .def_property_readonly("dae", [](const Result& r) -> const PlantRun& { return r.dae; }, py::return_value_policy::reference_internal)
      .def_property_readonly("ode", [](const Result& r) -> const PlantRun& { return r.ode; }, py::return_value_policy::reference_internal)
      .def_property_readonly("checks", [](const Result& r) {
        py::list l;
        for (const validation::Check& c : r.checks) l.append(check_dict(c));
        return l;
      })
      .def_property_readonly("failed_checks", [](const Result& r) {
        py::list l;
        for (const validation::Check& c : r.failed_checks) l.append(check_dict(c));
        return l;
      })
      .def_property_readonly("metrics", [](const Result& r) { return json_to_python(validation::make_summary(r)["metrics"]); })
      .def_property_readonly("summary", [](const Result& r) { return json_to_python(validation::make_summary(r)); },
                             "summary.json's content, as a dict")
      .def(
          "_write",
          [](const Result& r, const std::string& dir, bool force, bool with_report) {
            py::gil_scoped_release release;
            validation::write_outputs(r, dir, force);
            if (with_report) report::write_report(dir);
          },
          "out_dir"_a, "force"_a, "report"_a)
      .def("__repr__", [](const Result& r) {
        return "<fivebar.Result '" + r.scenario.name + "': " + r.verdict + " (simulation " + r.simulation_verdict +
               ", controller " + r.controller_verdict + ")>";
      });
}
