#include "dae/dae_plant.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include <ida/ida_ls.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "model/constraint.hpp"
#include "model/kinematics.hpp"
#include "model/errors.hpp"
#include "model/serial_dynamics.hpp"
#include "model/trig.hpp"

namespace fivebar::dae {

/// The C callbacks IDA calls. They never throw: an exception is stored in
/// the plant and rethrown after IDASolve returns. Model errors (a state the
/// chain cannot take, hit by a trial step) are recoverable (+1: IDA retries
/// with a smaller step); anything else is fatal (-1).
struct IdaCallbacks {
  static int store(DaePlant* plant) {
    try {
      throw;
    } catch (const model::AssemblyError&) {
      plant->callback_error_ = std::current_exception();
      return 1;
    } catch (const model::SingularityError&) {
      plant->callback_error_ = std::current_exception();
      return 1;
    } catch (...) {
      plant->callback_error_ = std::current_exception();
      return -1;
    }
  }

  static int residual(sunrealtype t, N_Vector y, N_Vector yp, N_Vector r, void* user) {
    auto* plant = static_cast<DaePlant*>(user);
    try {
      const int n = plant->system_.layout().size;
      double* rr = N_VGetArrayPointer(r);
      plant->system_.residual(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), rr);
      if (const int bad = plant::first_nonfinite(rr, n);
          bad >= 0 && plant::first_nonfinite(N_VGetArrayPointer(y), n) < 0 && plant::first_nonfinite(N_VGetArrayPointer(yp), n) < 0) {
        const Vec2 u = plant->system_.torque(t, N_VGetArrayPointer(y));
        throw plant::NonFiniteError(plant::describe_nonfinite(t, u(0), u(1), "residual equation", bad));
      }
      return 0;
    } catch (...) {
      return store(plant);
    }
  }

  static int jacobian(sunrealtype t, sunrealtype cj, N_Vector y, N_Vector yp, N_Vector /*r*/, SUNMatrix jac,
                      void* user, N_Vector, N_Vector, N_Vector) {
    auto* plant = static_cast<DaePlant*>(user);
    try {
      const auto n = static_cast<Eigen::Index>(SUNDenseMatrix_Rows(jac));
      plant->system_.jacobian(t, cj, N_VGetArrayPointer(y), N_VGetArrayPointer(yp),
                              MatMap(SUNDenseMatrix_Data(jac), n, n));
      return 0;
    } catch (...) {
      return store(plant);
    }
  }

  static void error_handler(int /*code*/, const char* module, const char* function, char* msg, void* user) {
    auto* plant = static_cast<DaePlant*>(user);
    plant->last_message_ = std::string(module) + "/" + function + ": " + msg;
  }
};

DaePlant::DaePlant(const model::Parameters& p, const DaeOptions& options,
                   std::unique_ptr<controller::Controller> c)
    : plant::DrivenPlant(*this, {p.singularity_threshold, options.max_steps, "IDA_TOO_MUCH_WORK"}),
      controller_(std::move(c)),
      options_(options),
      system_(p, options, *(controller_ ? controller_ : throw std::invalid_argument("DaePlant: no controller"))),
      ws_(system_.layout().size, options.fivebar_kernels),
      dense_(N_VClone(ws_.y.get())) {
  check_created(dense_.get(), "N_VClone");
  sampler_ = dynamic_cast<controller::SampledController*>(controller_.get());
  if (sampler_) driver_.set_discrete_update(sampler_->options().period, [this](double t) { sample_input(t); });
}

void DaePlant::sample_input(double t) {
  const Layout& l = system_.layout();
  const double* y = driver_.state().data();
  controller::Measurement m;
  m.q = Eigen::Map<const Vec2>(y + l.q);
  m.dq = Eigen::Map<const Vec2>(y + l.v);
  sampler_->sample(t, m);
  restart();
}

DaePlant::~DaePlant() = default;

void DaePlant::reset(const Vec2& q, const Vec2& dq, double t0) {
  if (!q.allFinite() || !dq.allFinite() || !std::isfinite(t0)) {
    throw std::invalid_argument("DaePlant::reset: q, dq and t0 must be finite");
  }
  const Layout& l = system_.layout();
  double* y = N_VGetArrayPointer(ws_.y.get());
  double* yp = N_VGetArrayPointer(ws_.yp.get());
  system_.consistent_initial_values(t0, q, dq, y, yp);
  ida_t_ = t0;

  double* id = N_VGetArrayPointer(ws_.id.get());
  for (int i = 0; i < l.size; ++i) id[i] = 1.0;
  for (int i = 0; i < 2; ++i) id[l.lambda + i] = 0.0;
  if (l.mu >= 0) {
    for (int i = 0; i < 2; ++i) id[l.mu + i] = 0.0;
  }
  if (l.formulation == Formulation::index3) {
    // In the index-3 form the velocities are index-2 variables: their local
    // error estimate is as meaningless as lambda's, and IDA fails at the first
    // step unless they leave the error test too. id is read only by
    // IDACalcIC (never called here) and by the error-test suppression, so
    // marking them 0 changes nothing else (docs/dae.md).
    for (int i = 0; i < 4; ++i) id[l.v + i] = 0.0;
  }
  const double h0 = first_step(true);

  void* mem = ws_.ida.get();
  if (!initialised_) {
    check_ida(IDAInit(mem, &IdaCallbacks::residual, t0, ws_.y.get(), ws_.yp.get()), "IDAInit");
    check_ida(IDASetUserData(mem, this), "IDASetUserData");
    check_ida(IDASetErrHandlerFn(mem, &IdaCallbacks::error_handler, this), "IDASetErrHandlerFn");
    check_ida(IDASetLinearSolver(mem, ws_.linear_solver.get(), ws_.jacobian.get()), "IDASetLinearSolver");
    if (options_.analytic_jacobian) check_ida(IDASetJacFn(mem, &IdaCallbacks::jacobian), "IDASetJacFn");
    initialised_ = true;
  } else {
    check_ida(IDAReInit(mem, t0, ws_.y.get(), ws_.yp.get()), "IDAReInit");
  }
  double* atol = N_VGetArrayPointer(ws_.atol.get());
  for (int i = 0; i < l.size; ++i) atol[i] = id[i] > 0.5 ? options_.atol : options_.algebraic_atol;
  check_ida(IDASVtolerances(mem, options_.rtol, ws_.atol.get()), "IDASVtolerances");
  check_ida(IDASetId(mem, ws_.id.get()), "IDASetId");
  check_ida(IDASetSuppressAlg(mem, SUNTRUE), "IDASetSuppressAlg");
  // IDA counts max_steps per IDASolve call, which is one step here: the
  // driver keeps the bound per advance_to, with IDA's flag name for it
  check_ida(IDASetMaxNumSteps(mem, options_.max_steps), "IDASetMaxNumSteps");
  check_ida(IDASetInitStep(mem, h0), "IDASetInitStep");
  check_ida(IDASetNonlinConvCoef(mem, options_.newton_coefficient_in_force()), "IDASetNonlinConvCoef");
  // A start exactly at the threshold would be a root at t0; reset refused it
  // already through rho, so the margin is above the threshold here.
  before_restart_ = {};
  callback_error_ = nullptr;
  last_message_.clear();
  driver_.reset(t0);
  if (sampler_) sample_input(t0);
}

PlantStatus DaePlant::advance_to(double t, bool stop_exactly) {
  if (!initialised_) throw std::logic_error("DaePlant::advance_to before reset");
  // One IDA step at a time (IDA_ONE_STEP) through the driver, which checks
  // the singularity margin after each and locates a crossing on IDA's
  // interpolant. This replaces IDA's root finder, whose checks at every
  // output return cost about as much as fivebar's residuals
  // (docs/benchmarks.md).
  return driver_.advance_to(t, stop_exactly);
}

void DaePlant::step(double t_goal, bool stop) {
  void* mem = ws_.ida.get();
  if (stop) check_ida(IDASetStopTime(mem, t_goal), "IDASetStopTime");
  callback_error_ = nullptr;
  const int flag = IDASolve(mem, t_goal, &ida_t_, ws_.y.get(), ws_.yp.get(), IDA_ONE_STEP);
  // SUNDIALS 6.4 has no IDAClearStopTime, and IDA keeps a stop time it
  // reached through an ordinary return (nor does IDAReInit clear it): move it
  // out of reach so that the next step runs free.
  if (stop && flag >= 0) check_ida(IDASetStopTime(mem, std::numeric_limits<double>::max()), "IDASetStopTime");
  if (flag >= 0) return;
  // IDA leaves y at the last successful step; the stored exception, if a
  // callback threw, is the root cause.
  if (callback_error_) {
    try {
      std::rethrow_exception(callback_error_);
    } catch (const plant::NonFiniteError&) {
      throw;  // the driver stops the plant as diverged
    } catch (const controller::ControllerError&) {
      throw;  // the controller's own failure, whatever IDA made of it
    } catch (...) {
      if (flag != IDA_CONV_FAIL && flag != IDA_ERR_FAIL) throw;
    }
  }
  IDAGetCurrentTime(mem, &ida_t_);
  const char* name = IDAGetReturnFlagName(flag);
  const std::string flag_name = name ? name : "unknown";
  std::free(const_cast<char*>(name));
  std::ostringstream os;
  if (!last_message_.empty()) os << " (" << last_message_ << ")";
  if (options_.formulation == Formulation::index3 && flag == IDA_CONV_FAIL) {
    sunrealtype h_tried = 0.0;
    IDAGetCurrentStep(mem, &h_tried);
    if (const double floor = system_.index3_step_floor(stepper_state()); h_tried < floor) {
      os << "; index3: the step " << h_tried << " s is below the index-3 round-off floor h3 = " << floor
         << " s, where the multipliers' Newton corrections exceed their tolerance (docs/dae.md); ggl has no such "
            "floor";
    }
  }
  if (callback_error_) {
    try {
      std::rethrow_exception(callback_error_);
    } catch (const std::exception& e) {
      os << "; last model error: " << e.what();
    }
  }
  throw plant::StepFailure(flag_name, os.str());
}

void DaePlant::interpolate(double t, double* x) {
  check_ida(IDAGetDky(ws_.ida.get(), t, 0, dense_.get()), "IDAGetDky");
  const double* from = N_VGetArrayPointer(dense_.get());
  std::copy(from, from + system_.layout().size, x);
}

std::string DaePlant::describe() const {
  std::ostringstream os;
  os << "DAE plant (" << to_string(options_.formulation) << ", rtol " << options_.rtol << ")";
  return os.str();
}

std::string DaePlant::component_name(int i) const {
  const Layout& l = system_.layout();
  auto in = [i](int first, int n) { return first >= 0 && i >= first && i < first + n; };
  if (in(l.q, 4)) return plant::numbered_name("q", i - l.q + 1);
  if (in(l.v, 4)) return plant::numbered_name("dq", i - l.v + 1);
  if (in(l.lambda, 2)) return plant::numbered_name("lambda", i - l.lambda + 1);
  if (in(l.mu, 2)) return plant::numbered_name("mu", i - l.mu + 1);
  if (in(l.xi, l.n_xi)) return plant::numbered_name("xi", i - l.xi + 1);
  return "work";
}

double DaePlant::speed(const double* x) const {
  const Layout& l = system_.layout();
  return std::hypot(x[l.v], x[l.v + 1]);
}

double DaePlant::estimate_initial_step() const {
  // y'' by a forward difference of y' along the motion: a consistent y' at
  // y + eps y' (one more KKT solve), minus the one at y.
  const Layout& l = system_.layout();
  const auto n = static_cast<std::size_t>(l.size);
  const double* y = N_VGetArrayPointer(ws_.y.get());
  const double* yp = N_VGetArrayPointer(ws_.yp.get());
  const double* id = N_VGetArrayPointer(ws_.id.get());
  double yp_scale = 0.0;
  for (std::size_t i = 0; i < n; ++i) yp_scale = std::max(yp_scale, std::abs(yp[i]) / (1.0 + std::abs(y[i])));
  const double eps = 1e-7 / std::max(1.0, yp_scale);
  std::vector<double> y1(y, y + n), yp1(n);
  for (std::size_t i = 0; i < n; ++i) y1[i] += eps * yp[i];
  system_.complete_consistent_values(ida_t_ + eps, y1.data(), yp1.data());
  double h = 1e-3;
  for (std::size_t i = 0; i < n; ++i) {
    if (id[i] < 0.5) continue;
    const double ypp = std::abs(yp1[i] - yp[i]) / eps;
    const double tol = options_.rtol * std::abs(y[i]) + options_.atol;
    if (ypp > 0.0) h = std::min(h, 0.5 * std::sqrt(2.0 * tol / ypp));
  }
  return std::max(h, 1e-14);
}

double DaePlant::first_step(bool refuse) const {
  const double accurate = estimate_initial_step();
  const double chosen = options_.initial_step > 0.0 ? options_.initial_step : accurate;
  if (system_.layout().formulation != Formulation::index3) return chosen;
  const double floor = system_.index3_step_floor(N_VGetArrayPointer(ws_.y.get()));
  if (refuse && accurate < kIndex3RefuseRatio * floor) {
    std::ostringstream os;
    os << "index3 cannot start this run: the error test needs a first step of about " << accurate
       << " s here, " << floor / accurate << " times below the index-3 round-off floor h3 = " << floor
       << " s, under which the multipliers' Newton corrections (rounding amplified by 1/h^2) exceed their "
          "tolerance and IDA fails to converge (docs/dae.md, index3); use ggl or index1";
    throw std::invalid_argument(os.str());
  }
  return options_.initial_step > 0.0 ? chosen : std::max(chosen, kIndex3StartLift * floor);
}

void DaePlant::restart() {
  if (!initialised_) throw std::logic_error("DaePlant::restart before reset");
  restart(driver_.time(), driver_.state().data());
  driver_.restarted();
}

void DaePlant::restart(double t, const double* x) {
  double* y = N_VGetArrayPointer(ws_.y.get());
  double* yp = N_VGetArrayPointer(ws_.yp.get());
  std::copy(x, x + system_.layout().size, y);
  system_.complete_consistent_values(t, y, yp);
  before_restart_.add_counters(ida_counters());
  check_ida(IDAReInit(ws_.ida.get(), t, ws_.y.get(), ws_.yp.get()), "IDAReInit");
  ida_t_ = t;
  if (options_.initial_step == 0.0) check_ida(IDASetInitStep(ws_.ida.get(), first_step(false)), "IDASetInitStep");
}

plant::Row DaePlant::sample() const {
  if (!initialised_) throw std::logic_error("DaePlant::sample before reset");
  const Layout& l = system_.layout();
  const double* y = driver_.state().data();
  const double t = driver_.time();
  const model::Parameters& p = system_.parameters();
  plant::Row s;
  s.t = t;
  s.q = Eigen::Map<const Vec4>(y + l.q);
  s.dq = Eigen::Map<const Vec4>(y + l.v);
  s.u = system_.torque(t, y);
  s.lambda = Eigen::Map<const Vec2>(y + l.lambda);
  // one trig of q' for the four terms (each would compute the same one)
  const model::JointTrig trig = model::calc_joint_trig(s.q);
  s.phi = model::calc_constraint(p, trig);
  s.dphi = model::calc_constraint_jacobian(p, trig) * s.dq;
  s.kinetic = model::calc_kinetic_energy(p, trig, s.dq);
  s.energy = s.kinetic + model::calc_potential_energy(p, trig);  // calc_total_energy's sum
  s.work = y[l.work];
  s.margin = model::calc_singularity_margin(trig);  // DaeSystem::singularity_margin's
  s.xi.assign(y + l.xi, y + l.xi + l.n_xi);
  return s;
}

SolverStats DaePlant::stats() const {
  SolverStats s;
  if (!initialised_) return s;
  s = ida_counters();
  s.add_counters(before_restart_);
  s.wall_time_s = driver_.wall_time_s();
  return s;
}

SolverStats DaePlant::ida_counters() const {
  SolverStats s;
  void* mem = ws_.ida.get();
  long res = 0, lin_res = 0;
  check_ida(IDAGetNumSteps(mem, &s.steps), "IDAGetNumSteps");
  check_ida(IDAGetNumResEvals(mem, &res), "IDAGetNumResEvals");
  check_ida(IDAGetNumLinResEvals(mem, &lin_res), "IDAGetNumLinResEvals");
  check_ida(IDAGetNumJacEvals(mem, &s.jacobian_evals), "IDAGetNumJacEvals");
  check_ida(IDAGetNumErrTestFails(mem, &s.error_test_failures), "IDAGetNumErrTestFails");
  check_ida(IDAGetNumNonlinSolvConvFails(mem, &s.nonlinear_failures), "IDAGetNumNonlinSolvConvFails");
  s.rhs_evals = res + lin_res;
  return s;
}

}  // namespace fivebar::dae
