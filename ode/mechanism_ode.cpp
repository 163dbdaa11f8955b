#include "ode/mechanism_ode.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "model/parameters.hpp"

namespace fivebar::ode {

using model::MatX;
using model::VecX;

MechanismOde::MechanismOde(const model::Mechanism& mechanism, const MechanismOdeOptions& options, model::MechanismInput input)
    : MechanismOde(mechanism, options, model::make_law(std::move(input)).get()) {}

MechanismOde::MechanismOde(const model::Mechanism& mechanism, const MechanismOdeOptions& options, const model::MechanismLaw* law)
    : plant::DrivenPlant(*this, {options.singularity_threshold, options.max_steps, "ODE_TOO_MANY_STEPS"}),
      mechanism_(mechanism),
      options_(options),
      law_(law ? law->clone() : nullptr),
      ni_(mechanism.nq() - mechanism.nc()),
      nq_(mechanism.nq()),
      nc_(mechanism.nc()),
      ns_(law_ ? law_->state_size() : 0),
      with_work_(law_ != nullptr || mechanism.dissipative()),
      nx_(2 * ni_ + ns_ + (with_work_ ? 1 : 0)),
      data_(mechanism.make_data()),
      q_(VecX::Zero(nq_)),
      v_(VecX::Zero(nq_)),
      dq_(VecX::Zero(nq_)),
      u_(VecX::Zero(mechanism.nu())),
      xi_(VecX::Zero(ns_)),
      dxi_(VecX::Zero(ns_)),
      reduced_force_(VecX::Zero(ni_)),
      input_force_(VecX::Zero(nq_)),
      x_probe_(VecX::Zero(nx_)),
      f0_(VecX::Zero(nx_)),
      f1_(VecX::Zero(nx_)),
      q_out_(VecX::Zero(nq_)),
      v_out_(VecX::Zero(nq_)),
      xi_out_(VecX::Zero(ns_)),
      x_(VecX::Zero(nx_)),
      own_watch_(options.max_steps, std::nullopt, nullptr) {
  driver_.set_watch(&own_watch_);
  if (!(options_.rtol > 0.0 && options_.rtol < 1.0)) throw std::invalid_argument("MechanismOdeOptions::rtol must be in (0, 1)");
  if (!(options_.atol > 0.0)) throw std::invalid_argument("MechanismOdeOptions::atol must be > 0");
  if (ni_ < 1) throw std::invalid_argument("MechanismOde: the mechanism has no independent coordinate");
  stepper_ = DenseStepper::make(options_.stepper, options_.atol, options_.rtol, nx_, this);
}

void MechanismOde::complete(const double* x) const {
  const std::vector<int>& ind = mechanism_.independent();
  if (tangent_ready_ && nc_ > 0) {
    // Newton's first guess from the last evaluation's q along the manifold
    // to second order in dq_i = q_i - q_i,last, from the factors of Phi_d
    // that evaluation left in the data: the tangent dq = rho dq_i and the
    // curvature q_d'' = -Phi_d^-1 gamma(q, dq) of the path q' = dq (q_i'' =
    // 0), q_d + dq_d + q_d'' / 2. The start is O(|dq_i|^3) off the manifold
    // (O(|dq_i|) without a predictor): at an integrator's stage spacing one
    // Newton step then reaches the rounding floor. Where the mechanism has
    // no cheap gamma the tangent alone, O(|dq_i|^2).
    for (int k = 0; k < ni_; ++k) dq_(ind[model::ix(k)]) = x[k] - q_(ind[model::ix(k)]);
    model::complete_velocity_mapped(mechanism_, terms_, &dq_);
    const std::vector<int>& dep = mechanism_.dependent();
    if (mechanism_.calc_velocity_product(q_, dq_, *data_)) {
      curvature_ = data_->gamma;
      data_->lu.solve_in_place(curvature_);  // -q_d''
      for (int j = 0; j < nc_; ++j) q_(dep[model::ix(j)]) += dq_(dep[model::ix(j)]) - 0.5 * curvature_(j);
    } else {
      for (int j : dep) q_(j) += dq_(j);
    }
  }
  tangent_ready_ = false;
  for (int k = 0; k < ni_; ++k) {
    q_(ind[model::ix(k)]) = x[k];
    v_(ind[model::ix(k)]) = x[ni_ + k];
  }
  model::AssemblyReport r = mechanism_.assemble(&q_, *data_);
  stats_.newton_iterations += r.iterations;
  if (r.outcome != model::AssemblyOutcome::ok && anchor_.size() == q_.size()) {
    for (int j : mechanism_.dependent()) q_(j) = anchor_(j);
    r = mechanism_.assemble(&q_, *data_);
    stats_.newton_iterations += r.iterations;
  }
  if (r.outcome != model::AssemblyOutcome::ok) {
    std::ostringstream os;
    os << "Newton cannot assemble the mechanism at q_i = (";
    for (int k = 0; k < ni_; ++k) os << (k ? ", " : "") << x[k];
    os << "): max |phi| = " << r.residual << " after " << r.iterations << " iterations";
    throw MechanismStateError(os.str(), false);
  }
  // assemble() ended with phi_q at q_: one factorisation for the measure and the rates
  const double measure = mechanism_.factor_dependent_block(*data_);
  measure_ = measure;
  // the relaxed floor, not the threshold: the driver checks that at the
  // accepted steps, and locates the crossing on the dense output
  const double floor = std::min(options_.singularity_threshold, model::kRelaxedSingularityThreshold);
  if (!(measure >= floor)) {
    std::ostringstream os;
    os << "the mechanism's singularity measure " << measure << " is below " << floor
       << ": the dependent coordinates no longer follow from the independent ones (rho does not exist there)";
    throw MechanismStateError(os.str(), true);
  }
  // rho first: the rates, the reduced terms and the next predictor take it
  model::calc_dependent_map(mechanism_, *data_, &terms_);
  model::complete_velocity_mapped(mechanism_, terms_, &v_);
  tangent_ready_ = true;
}

void MechanismOde::rhs(double t, const double* x, double* dxdt) const {
  ++stats_.rhs;
  complete(x);
  mechanism_.calc_dynamics(q_, v_, *data_);
  const model::MechanismData& d = *data_;
  if (law_) {
    xi_ = Eigen::Map<const VecX>(x + 2 * ni_, ns_);
    law_->input(t, xi_, q_, v_, &u_);
    if (ns_ > 0) law_->derivative(t, xi_, q_, v_, &dxi_);
  }
  // D a_i = rho^T B u - b, with the factors of Phi_d that complete() left
  model::calc_reduced_terms_mapped(mechanism_, *data_, &terms_);
  // rho^T B u - b in loops (Eigen's dynamic-size products cost more in
  // dispatch than in arithmetic here)
  for (int k = 0; k < ni_; ++k) reduced_force_(k) = -terms_.bias(k);
  const auto nu = static_cast<int>(u_.size());
  if (nu > 0) {
    const double* actuation = d.actuation.data();  // column-major, nq x nu
    for (int r = 0; r < nq_; ++r) input_force_(r) = 0.0;
    for (int k = 0; k < nu; ++k) {
      for (int r = 0; r < nq_; ++r) input_force_(r) += actuation[k * nq_ + r] * u_(k);
    }
    const double* rho = terms_.rho.data();  // column-major, nq x ni
    for (int k = 0; k < ni_; ++k) {
      double sum = 0.0;
      for (int r = 0; r < nq_; ++r) sum += rho[k * nq_ + r] * input_force_(r);
      reduced_force_(k) += sum;
    }
  }
  if (!mass_lu_.compute(terms_.mass)) throw MechanismStateError("the reduced mass matrix rho^T M rho is singular", true);
  mass_lu_.solve_in_place(reduced_force_);  // a_i
  for (int k = 0; k < ni_; ++k) {
    dxdt[k] = x[ni_ + k];
    dxdt[ni_ + k] = reduced_force_(k);
  }
  for (int k = 0; k < ns_; ++k) dxdt[2 * ni_ + k] = dxi_(k);
  if (with_work_) dxdt[nx_ - 1] = model::calc_nonconservative_power(d, u_, v_);  // W' = P
  if (const int bad = plant::first_nonfinite(dxdt, nx_); bad >= 0) {
    // at a finite state (complete() assembled it) the input or the model
    // gave NaN: the run cannot go on (the driver stops it as diverged)
    std::ostringstream os;
    os << "the rate of " << component_name(bad) << " is not finite at t = " << t << " s";
    if (u_.size() > 0 && !u_.allFinite()) os << " (the input u is not finite)";
    throw plant::NonFiniteError(os.str());
  }
  last_rhs_.remember(t, x, dxdt, static_cast<std::size_t>(nx_));
}

void MechanismOde::jacobian(double t, const double* x, double* jac, double* dfdt) const {
  // forward differences of x', column by column (row-major output); x' does
  // not depend on W (the last entry, where there is one): its column is
  // zero, without an evaluation
  const int n = nx_;
  const double root_eps = std::sqrt(std::numeric_limits<double>::epsilon());
  if (const double* f = last_rhs_.at(t, x, static_cast<std::size_t>(n))) {
    f0_ = Eigen::Map<const VecX>(f, n);  // the stepper evaluated f here just before
  } else {
    rhs(t, x, f0_.data());
  }
  const int nd = 2 * ni_ + ns_;  // the columns x' depends on
  for (int j = 0; j < nd; ++j) {
    x_probe_ = Eigen::Map<const VecX>(x, n);
    const double h = root_eps * std::max(1.0, std::abs(x[j]));
    x_probe_(j) += h;
    rhs(t, x_probe_.data(), f1_.data());
    for (int i = 0; i < n; ++i) jac[i * n + j] = (f1_(i) - f0_(i)) / h;
  }
  for (int j = nd; j < n; ++j) {
    for (int i = 0; i < n; ++i) jac[i * n + j] = 0.0;
  }
  // a time-dependent input needs df/dt, which the difference in t gives; a
  // law that says it ignores t (and no law) has none
  if (!law_ || law_->time_invariant()) {
    std::fill(dfdt, dfdt + n, 0.0);
    return;
  }
  const double ht = root_eps * std::max(1.0, std::abs(t));
  rhs(t + ht, x, f1_.data());
  for (int i = 0; i < n; ++i) dfdt[i] = (f1_(i) - f0_(i)) / ht;
}

void MechanismOde::reset(double t0, const VecX& q0, const VecX& v0) {
  if (q0.size() != nq_ || v0.size() != nq_) throw std::invalid_argument("MechanismOde::reset: q0 and v0 need nq entries");
  q_ = q0;  // the dependent entries are Newton's first guess: they pick the branch
  v_ = v0;
  const std::vector<int>& ind = mechanism_.independent();
  for (int k = 0; k < ni_; ++k) {
    x_(k) = q0(ind[model::ix(k)]);
    x_(ni_ + k) = v0(ind[model::ix(k)]);
  }
  if (with_work_) x_(nx_ - 1) = 0.0;  // W from t0
  anchor_.resize(0);
  last_rhs_.forget();
  tangent_ready_ = false;  // q0's own dependent values pick the branch
  complete(x_.data());
  if (!(measure_ >= options_.singularity_threshold)) {
    std::ostringstream os;
    os << "the start's singularity measure " << measure_ << " is below the threshold " << options_.singularity_threshold;
    throw MechanismStateError(os.str(), true);
  }
  if (ns_ > 0) {
    law_->initial_state(q_, v_, &xi_out_);
    x_.segment(2 * ni_, ns_) = xi_out_;
  }
  anchor_ = q_;
  q_out_ = q_;
  v_out_ = v_;
  // a first trial step from the rate scale; odeint's controller adapts it
  stepper_->initialize(x_.data(), t0, 1e-6);
  stats_ = {};
  driver_.reset(t0);
}

plant::Status MechanismOde::advance_to(double t) {
  const plant::Status s = driver_.advance_to(t, false);
  if (s == plant::Status::diverged) return s;
  const double* x = driver_.state().data();
  try {
    complete(x);
  } catch (const MechanismStateError&) {
    // a stop's state at the last accepted step inside the band: its
    // coordinates are the last step's
    return s;
  }
  q_out_ = q_;
  v_out_ = v_;
  xi_out_ = Eigen::Map<const VecX>(x + 2 * ni_, ns_);
  return s;
}

void MechanismOde::step(double /*t_goal*/, bool /*stop*/) {
  try {
    stepper_->do_step();
    ++stats_.steps;
    if (plant::first_nonfinite(stepper_->current_state(), nx_) >= 0) return;  // the driver stops it as diverged
    complete(stepper_->current_state());  // the measure for margin(), and the anchor
    anchor_ = q_;
  } catch (const MechanismStateError& e) {
    tangent_ready_ = false;
    if (anchor_.size() == q_.size()) q_ = anchor_;
    throw plant::StepFailure(e.singular() ? "ODE_SINGULAR_STAGE" : "ODE_NEWTON_FAILED", std::string(" (") + e.what() + ")",
                             std::string("; ") + e.what());
  } catch (const model::InputError&) {
    throw;  // the input law gave up: not the plant's failure
  } catch (const plant::NonFiniteError&) {
    throw;
  } catch (const std::runtime_error& e) {  // odeint's step adjustment, or the law's own refusal at a trial state
    throw plant::StepFailure("ODE_STEP_FAILED", std::string(" (") + e.what() + ")", std::string("; ") + e.what());
  }
}

double MechanismOde::margin(const double* x) const {
  if (x == stepper_->current_state()) return measure_;  // complete() ran there after the step
  try {
    complete(x);
  } catch (const MechanismStateError&) {
    return 0.0;  // not assemblable on the branch, or below the floor: past the crossing
  }
  return measure_;
}

double MechanismOde::speed(const double* x) const {
  double sum = 0.0;
  for (int k = 0; k < mechanism_.nu(); ++k) sum += x[ni_ + k] * x[ni_ + k];  // the actuated coordinates lead the independent ones
  return std::sqrt(sum);
}

std::string MechanismOde::component_name(int i) const {
  const std::vector<std::string>& names = mechanism_.coordinate_names();
  const std::vector<int>& ind = mechanism_.independent();
  if (i < ni_) return names[model::ix(ind[model::ix(i)])];
  if (i < 2 * ni_) return "v_" + names[model::ix(ind[model::ix(i - ni_)])];
  if (i < 2 * ni_ + ns_) return plant::numbered_name("xi", i - 2 * ni_ + 1);
  return "work";
}

std::string MechanismOde::describe() const {
  std::ostringstream os;
  os << "general ODE plant (" << (options_.stepper == DenseStepperKind::dopri5 ? "dopri5" : "rosenbrock4") << ", rtol "
     << options_.rtol << ")";
  return os.str();
}

}  // namespace fivebar::ode
