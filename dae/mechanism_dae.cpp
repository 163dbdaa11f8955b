#include "dae/mechanism_dae.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <sstream>
#include <string>
#include <utility>

#include <Eigen/Dense>
#include <ida/ida.h>
#include <ida/ida_ls.h>

namespace fivebar::dae {
namespace {

using model::MatX;
using model::VecX;

int residual_callback(realtype t, N_Vector y, N_Vector yp, N_Vector r, void* user) {
  auto* plant = static_cast<MechanismDae*>(user);
  try {
    plant->residual(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), N_VGetArrayPointer(r));
    return 0;
  } catch (const model::InputError&) {
    plant->keep_input_error(std::current_exception());
    return -1;  // the input law gave up: IDA stops, advance_to rethrows it
  } catch (const plant::NonFiniteError&) {
    plant->keep_input_error(std::current_exception());
    return -1;  // NaN at a finite state: the driver stops the plant as diverged
  } catch (const std::exception&) {
    return 1;  // recoverable: IDA retries with a smaller step
  }
}

void silent_error_handler(int, const char*, const char*, char*, void*) {}

}  // namespace

MechanismDae::MechanismDae(const model::Mechanism& mechanism, const MechanismDaeOptions& options, model::MechanismInput input)
    : MechanismDae(mechanism, options, model::make_law(std::move(input)).get()) {}

MechanismDae::MechanismDae(const model::Mechanism& mechanism, const MechanismDaeOptions& options, const model::MechanismLaw* law)
    : plant::DrivenPlant(*this, {-1.0, options.max_steps, "IDA_TOO_MUCH_WORK"}),  // no singularity stop: the closure is held through them
      mechanism_(mechanism),
      options_(options),
      law_(law ? law->clone() : nullptr),
      data_(mechanism.make_data()),
      nq_(mechanism.nq()),
      nc_(mechanism.nc()),
      ns_(law_ ? law_->state_size() : 0),
      ggl_(options.formulation == Formulation::ggl),
      with_work_(law_ != nullptr || mechanism.dissipative()),
      size_(2 * mechanism.nq() + (ggl_ ? 2 : 1) * mechanism.nc() + ns_ + (with_work_ ? 1 : 0)),
      ws_(size_, false),
      dense_(N_VClone(ws_.y.get())),
      q_(VecX::Zero(nq_)),
      v_(VecX::Zero(nq_)),
      u_(VecX::Zero(mechanism.nu())),
      xi_(VecX::Zero(ns_)),
      dxi_(VecX::Zero(ns_)),
      margin_data_(mechanism.make_data()),
      own_watch_(options.max_steps, std::nullopt, nullptr) {
  check_created(dense_.get(), "N_VClone");
  driver_.set_watch(&own_watch_);
  if (!(options_.rtol > 0.0 && options_.rtol < 1.0)) throw std::invalid_argument("MechanismDaeOptions::rtol must be in (0, 1)");
  if (!(options_.atol > 0.0)) throw std::invalid_argument("MechanismDaeOptions::atol must be > 0");
  if (options_.max_steps < 1) throw std::invalid_argument("MechanismDaeOptions::max_steps must be >= 1");
}

MechanismDae::~MechanismDae() = default;

void MechanismDae::unpack(const double* y) {
  q_ = Eigen::Map<const VecX>(y, nq_);
  v_ = Eigen::Map<const VecX>(y + nq_, nq_);
  xi_ = Eigen::Map<const VecX>(y + law_index(), ns_);
}

void MechanismDae::residual(double t, const double* y, const double* yp, double* r) {
  unpack(y);
  mechanism_.calc_dynamics(q_, v_, *data_);
  if (law_) {
    law_->input(t, xi_, q_, v_, &u_);
    if (ns_ > 0) law_->derivative(t, xi_, q_, v_, &dxi_);
  }
  const Eigen::Map<const VecX> qp(yp, nq_), vp(yp + nq_, nq_), lambda(y + 2 * nq_, nc_);
  Eigen::Map<VecX> rq(r, nq_), rv(r + nq_, nq_), rc(r + 2 * nq_, nc_);
  const model::MechanismData& d = *data_;
  rq = qp - v_;
  rv = d.bias;
  rv.noalias() += d.mass * vp;
  if (u_.size() > 0) rv.noalias() -= d.actuation * u_;
  rv.noalias() -= d.phi_q.transpose() * lambda;
  switch (options_.formulation) {
    case Formulation::ggl: {
      const Eigen::Map<const VecX> mu(y + mu_index(), nc_);
      rq.noalias() -= d.phi_q.transpose() * mu;
      rc = d.phi;
      Eigen::Map<VecX>(r + mu_index(), nc_).noalias() = d.phi_q * v_;
      break;
    }
    case Formulation::index1:  // d^2 phi / dt^2 = Phi_q v' + gamma = 0
      rc = d.gamma;
      rc.noalias() += d.phi_q * vp;
      break;
    case Formulation::index3:
      rc = d.phi;
      break;
  }
  for (int k = 0; k < ns_; ++k) r[law_index() + k] = yp[law_index() + k] - dxi_(k);
  if (with_work_) r[work_index()] = yp[work_index()] - model::calc_nonconservative_power(d, u_, v_);
  if (!Eigen::Map<const VecX>(r, size_).allFinite()) {
    // at a finite state the input or the model gave NaN: the run cannot go
    // on; at a non-finite trial state IDA retries with a smaller step
    if (plant::first_nonfinite(y, size_) < 0 && plant::first_nonfinite(yp, size_) < 0) {
      std::ostringstream os;
      os << "the residual equation " << plant::first_nonfinite(r, size_) << " is not finite at t = " << t << " s";
      if (u_.size() > 0 && !u_.allFinite()) os << " (the input u is not finite)";
      throw plant::NonFiniteError(os.str());
    }
    throw std::runtime_error("non-finite residual");
  }
}

VecX MechanismDae::acceleration_level(double t, const VecX& q, const VecX& v, const VecX& xi) {
  mechanism_.calc_dynamics(q, v, *data_);
  if (law_) law_->input(t, xi, q, v, &u_);
  MatX k;
  VecX rhs;
  model::calc_acceleration_system(*data_, u_, &k, &rhs);
  const Eigen::FullPivLU<MatX> lu(k);
  if (!lu.isInvertible()) throw std::invalid_argument("MechanismDae::reset: the start is at a singular configuration");
  return lu.solve(rhs);
}

double MechanismDae::first_step(double t0, const VecX& q0, const VecX& v0, const VecX& a0, const VecX& xi0,
                                const VecX& xi_rate0) {
  // IDA's own first step, from |y'| alone, is far too small on a start at
  // rest with large accelerations, and an index-2 Newton iteration cannot
  // converge at such a step (its multipliers' corrections grow like 1/h).
  // Instead: the step whose second-order term meets the tolerance, with
  // y'' from a forward difference of the accelerations along the motion.
  const double scale = std::max({1.0, v0.cwiseAbs().maxCoeff(), a0.cwiseAbs().maxCoeff()});
  const double eps = 1e-7 / scale;
  const VecX a1 = acceleration_level(t0 + eps, q0 + eps * v0, v0 + eps * a0, xi0 + eps * xi_rate0).head(nq_);
  double h = 1e-3;
  for (int i = 0; i < nq_; ++i) {
    const double tol_q = options_.rtol * std::abs(q0(i)) + options_.atol;
    const double tol_v = options_.rtol * std::abs(v0(i)) + options_.atol;
    const double jerk = std::abs(a1(i) - a0(i)) / eps;
    if (std::abs(a0(i)) > 0.0) h = std::min(h, 0.5 * std::sqrt(2.0 * tol_q / std::abs(a0(i))));
    if (jerk > 0.0) h = std::min(h, 0.5 * std::sqrt(2.0 * tol_v / jerk));
  }
  return std::max(h, 1e-14);
}

void MechanismDae::reset(double t0, const VecX& q0, const VecX& v0) {
  if (q0.size() != nq_ || v0.size() != nq_) throw std::invalid_argument("MechanismDae::reset: q0 and v0 need nq entries");
  q_ = q0;
  v_ = v0;
  mechanism_.calc_dynamics(q_, v_, *data_);
  const model::MechanismData& d = *data_;
  const double closure = nc_ > 0 ? d.phi.cwiseAbs().maxCoeff() : 0.0;
  const double velocity = nc_ > 0 ? (d.phi_q * v_).cwiseAbs().maxCoeff() : 0.0;
  // consistent within round-off of the mechanism's size
  const double limit = 1e-9 * std::max(1.0, nc_ > 0 ? d.phi_q.cwiseAbs().maxCoeff() : 0.0) * std::max(1.0, v_.cwiseAbs().maxCoeff());
  if (!(closure <= limit) || !(velocity <= limit)) {
    std::ostringstream os;
    os << "MechanismDae::reset: the start is not consistent: max |phi| = " << closure << ", max |Phi_q v| = " << velocity
       << " (limit " << limit << "; assemble() and complete_velocity() make a start consistent)";
    throw std::invalid_argument(os.str());
  }
  VecX xi0 = VecX::Zero(ns_), xi_rate0 = VecX::Zero(ns_);
  if (ns_ > 0) {
    law_->initial_state(q0, v0, &xi0);
    law_->derivative(t0, xi0, q0, v0, &xi_rate0);
  }
  const VecX x = acceleration_level(t0, q0, v0, xi0);
  const double power0 = model::calc_nonconservative_power(*data_, u_, v0);
  double* y = N_VGetArrayPointer(ws_.y.get());
  double* yp = N_VGetArrayPointer(ws_.yp.get());
  double* id = N_VGetArrayPointer(ws_.id.get());
  double* atol = N_VGetArrayPointer(ws_.atol.get());
  for (int i = 0; i < size_; ++i) {
    y[i] = 0.0;
    yp[i] = 0.0;
    // the error test sees q, v, the law's state and W; in the index-3 form the velocities
    // are index-2 variables whose local error estimate means as little as
    // lambda's, so they leave it too (IDASetSuppressAlg reads id, and
    // nothing else here does: IDACalcIC is never called)
    const bool law_state = i >= law_index() && i < law_index() + ns_;
    const bool tested = i < (options_.formulation == Formulation::index3 ? nq_ : 2 * nq_) || law_state ||
                        (with_work_ && i == work_index());
    id[i] = tested ? 1.0 : 0.0;
    atol[i] = tested ? options_.atol : 1.0;
  }
  for (int i = 0; i < nq_; ++i) {
    y[i] = q0(i);
    y[nq_ + i] = v0(i);
    yp[i] = v0(i);
    yp[nq_ + i] = x(i);
  }
  for (int i = 0; i < nc_; ++i) y[2 * nq_ + i] = -x(nq_ + i);
  for (int k = 0; k < ns_; ++k) {
    y[law_index() + k] = xi0(k);
    yp[law_index() + k] = xi_rate0(k);
  }
  if (with_work_) yp[work_index()] = power0;  // W(t0) = 0
  void* mem = ws_.ida.get();
  if (!initialised_) {
    check_ida(IDAInit(mem, &residual_callback, t0, ws_.y.get(), ws_.yp.get()), "IDAInit");
    check_ida(IDASetUserData(mem, this), "IDASetUserData");
    check_ida(IDASetErrHandlerFn(mem, &silent_error_handler, nullptr), "IDASetErrHandlerFn");
    check_ida(IDASetLinearSolver(mem, ws_.linear_solver.get(), ws_.jacobian.get()), "IDASetLinearSolver");
    initialised_ = true;
  } else {
    check_ida(IDAReInit(mem, t0, ws_.y.get(), ws_.yp.get()), "IDAReInit");
  }
  check_ida(IDASVtolerances(mem, options_.rtol, ws_.atol.get()), "IDASVtolerances");
  check_ida(IDASetId(mem, ws_.id.get()), "IDASetId");
  check_ida(IDASetSuppressAlg(mem, SUNTRUE), "IDASetSuppressAlg");
  check_ida(IDASetInitStep(mem, first_step(t0, q0, v0, x.head(nq_), xi0, xi_rate0)), "IDASetInitStep");
  ida_t_ = t0;
  input_error_ = nullptr;
  driver_.reset(t0);
  unpack(y);
}

plant::Status MechanismDae::advance_to(double t) {
  if (!initialised_) throw std::logic_error("MechanismDae::advance_to before reset");
  const plant::Status s = driver_.advance_to(t, true);
  if (s != plant::Status::diverged) unpack(driver_.state().data());
  return s;
}

void MechanismDae::step(double t_goal, bool stop) {
  void* mem = ws_.ida.get();
  if (stop) check_ida(IDASetStopTime(mem, t_goal), "IDASetStopTime");
  // Steps below a few units in the last place of t do not move t: IDA
  // would take its whole budget of them (200000 steps of 2e-20 s at t =
  // 5.5e-3 s, near a singularity under the compensator's inputs, took 5 s)
  // instead of failing. Refused at 64 eps |t| (a floor no step that moves
  // the state meets).
  const double step_floor = 64.0 * std::numeric_limits<double>::epsilon() * std::abs(t_goal);
  check_ida(IDASetMinStep(mem, step_floor), "IDASetMinStep");
  const int flag = IDASolve(mem, t_goal, &ida_t_, ws_.y.get(), ws_.yp.get(), IDA_ONE_STEP);
  // SUNDIALS 6.4 has no IDAClearStopTime (DaePlant::step)
  if (stop && flag >= 0) check_ida(IDASetStopTime(mem, std::numeric_limits<double>::max()), "IDASetStopTime");
  if (flag >= 0) return;
  if (input_error_) std::rethrow_exception(std::exchange(input_error_, nullptr));
  IDAGetCurrentTime(mem, &ida_t_);
  const char* name = IDAGetReturnFlagName(flag);
  const std::string flag_name = name ? name : "unknown";
  free(const_cast<char*>(name));  // NOLINT: C API contract
  std::ostringstream os;
  sunrealtype last_step = 0.0;
  if (IDAGetLastStep(mem, &last_step) == IDA_SUCCESS) os << " (last step " << last_step << " s)";
  sunrealtype tried = 0.0;
  if (IDAGetCurrentStep(mem, &tried) == IDA_SUCCESS && std::abs(tried) <= 2.0 * step_floor) {
    os << "; the step fell to the floor 64 eps t = " << step_floor << " s, below which t no longer moves";
  }
  throw plant::StepFailure(flag_name, os.str());
}

void MechanismDae::interpolate(double t, double* x) {
  check_ida(IDAGetDky(ws_.ida.get(), t, 0, dense_.get()), "IDAGetDky");
  const double* from = N_VGetArrayPointer(dense_.get());
  std::copy(from, from + size_, x);
}

void MechanismDae::restart(double, const double*) {
  throw std::logic_error("MechanismDae::restart: the plant stops exactly at every output time and is never restarted");
}

double MechanismDae::margin(const double* x) const {
  // Phi_q at q, its dependent block factored: the measure of the rows
  margin_q_ = Eigen::Map<const VecX>(x, nq_);
  mechanism_.calc_constraint(margin_q_, *margin_data_);
  return mechanism_.factor_dependent_block(*margin_data_);
}

double MechanismDae::speed(const double* x) const {
  double sum = 0.0;
  for (int k = 0; k < mechanism_.nu(); ++k) {
    const double rate = x[nq_ + mechanism_.independent()[model::ix(k)]];
    sum += rate * rate;
  }
  return std::sqrt(sum);
}

std::string MechanismDae::component_name(int i) const {
  const std::vector<std::string>& names = mechanism_.coordinate_names();
  if (i < nq_) return names[model::ix(i)];
  if (i < 2 * nq_) return "v_" + names[model::ix(i - nq_)];
  if (i < 2 * nq_ + nc_) return plant::numbered_name("lambda", i - 2 * nq_ + 1);
  if (ggl_ && i < mu_index() + nc_) return plant::numbered_name("mu", i - mu_index() + 1);
  if (i < law_index() + ns_) return plant::numbered_name("xi", i - law_index() + 1);
  return "work";
}

std::string MechanismDae::describe() const {
  std::ostringstream os;
  os << "general DAE plant (" << to_string(options_.formulation) << ", rtol " << options_.rtol << ")";
  return os.str();
}

// (before the first reset the driver holds no state: zeros)
double MechanismDae::work() const { return with_work_ && !driver_.state().empty() ? driver_.state()[model::ix(work_index())] : 0.0; }

VecX MechanismDae::lambda() const {
  if (driver_.state().empty()) return VecX::Zero(nc_);
  return Eigen::Map<const VecX>(driver_.state().data() + 2 * nq_, nc_);
}

MechanismDaeStats MechanismDae::stats() const {
  MechanismDaeStats s;
  void* mem = ws_.ida.get();
  if (!initialised_) return s;
  long value = 0;
  IDAGetNumSteps(mem, &value);
  s.steps = value;
  IDAGetNumResEvals(mem, &value);
  s.residuals = value;
  long lin = 0;
  IDAGetNumLinResEvals(mem, &lin);
  s.residuals += lin;
  IDAGetNumJacEvals(mem, &value);
  s.jacobians = value;
  return s;
}

}  // namespace fivebar::dae
