#pragma once
/// The reduced ODE of any Mechanism (model/mechanism.hpp) by coordinate
/// partitioning (docs/mechanisms.md, "The two plants of a mechanism"):
///
///   x = [ q_i | v_i | xi | W ]   (the nq - nc independent coordinates and
///       rates, the input law's own state xi (model::MechanismLaw, none for
///       a static law), and the work W of the inputs and dampers since the
///       start, only where there is an input or a damper: odeint's
///       rosenbrock4 measures its error in an RMS norm over every entry)
///   q_d from phi(q_i, q_d) = 0 by Newton at every evaluation (the general
///       sigma, started from the last evaluation along the manifold to
///       second order: it follows one branch),
///   v_d = -Phi_d^-1 Phi_i v_i (the general rho, taken first:
///       model::calc_dependent_map),
///   a_i from the reduced model D a_i + b = rho^T B u, D = rho^T M rho,
///       b = rho^T (h + M a0), a0 the accelerations at a_i = 0
///       (Phi_q a0 + gamma = 0; model::calc_reduced_terms_mapped, on the
///       factors of Phi_d the assembly left), D by LU,
///   x' = [ v_i | a_i | xi' | P ],  P = (B u) . v - dissipation
///       (model::calc_nonconservative_power; E - E0 - W is the energy balance).
///
/// The reduced model's a_i are those of the acceleration-level system
/// [M Phi_q^T; Phi_q 0] [a; -lambda] = [B u - h; -gamma] (both are
/// Lagrange's equations on the constraint manifold), at an ni x ni solve
/// instead of an (nq + nc)-square one. An evaluation refuses (throws
/// MechanismStateError) where Newton fails or the mechanism's singularity
/// measure falls below a relaxed floor (model::kRelaxedSingularityThreshold,
/// as the five-bar's: trial stages just past the threshold can be
/// evaluated, so that the crossing is located on the dense output).
///
/// The event logic is plant::Driver's, as for the five-bar's plants: the
/// singularity measure is checked after every accepted step and a crossing
/// of MechanismOdeOptions::singularity_threshold located by bisection on
/// the dense output (Status::singular there), a failed step inside the
/// singular band is a singular stop, a non-finite state a divergence, the
/// watch is consulted after every step.
///
/// Integrated by Boost.Odeint's dopri5 or rosenbrock4 (its Jacobian by
/// forward differences of x'), through the same DenseStepper as the
/// five-bar's ODE plant.

#include <memory>
#include <stdexcept>
#include <string>


#include "model/mechanism.hpp"
#include "ode/dense_stepper.hpp"
#include "ode/last_rhs.hpp"
#include "plant/driver.hpp"

namespace fivebar::ode {

/// An evaluation of the reduced ODE at a state the mechanism cannot take.
class MechanismStateError : public std::runtime_error {
 public:
  MechanismStateError(const std::string& what, bool singular) : std::runtime_error(what), singular_(singular) {}
  /// true: the singularity measure fell below the threshold; false: Newton
  /// could not assemble the dependent coordinates (it lost the branch)
  bool singular() const { return singular_; }

 private:
  bool singular_;
};

struct MechanismOdeOptions {
  DenseStepperKind stepper = DenseStepperKind::dopri5;
  double rtol = 1e-8;
  double atol = 1e-10;
  /// smallest admissible singularity measure (Mechanism::singularity_measure)
  double singularity_threshold = 1e-6;
  /// accepted steps over the whole run (the plant's own watch; a watch set replaces it)
  long max_steps = 500000;
};

struct MechanismOdeStats {
  long steps = 0;
  long rhs = 0;
  long newton_iterations = 0;  ///< the assemblies' iterations summed
};

class MechanismOde final : public OdeFunctions, private plant::Stepper, public plant::DrivenPlant {
 public:
  /// The mechanism is borrowed and must outlive the plant; the plant runs
  /// its own clone of the law (none: u = 0).
  MechanismOde(const model::Mechanism& mechanism, const MechanismOdeOptions& options, const model::MechanismLaw* law);
  /// A static law u(t, q, v) (an empty function: u = 0).
  MechanismOde(const model::Mechanism& mechanism, const MechanismOdeOptions& options, model::MechanismInput input = {});

  /// Starts at (t0, q0, v0): q0's dependent coordinates select the branch
  /// and are re-assembled; v0's dependent rates are recomputed; the law's
  /// state starts at its initial_state(q0, v0). Throws MechanismStateError
  /// where Newton fails or the measure is below the threshold.
  void reset(double t0, const model::VecX& q0, const model::VecX& v0);
  /// Integrates to t and completes q, v there. Returns ok, or how the plant
  /// stopped: singular (at the crossing, or at the last step inside the
  /// singular band), diverged (time() stays at the last output), stopped
  /// (the watch). Throws plant::SolverError where a step fails elsewhere
  /// (flag ODE_NEWTON_FAILED where Newton lost the branch), and the input
  /// law's model::InputError.
  plant::Status advance_to(double t);
  /// The run's watch (null: the plant's own, with options.max_steps).
  void set_watch(const plant::RunWatch* watch) { driver_.set_watch(watch ? watch : &own_watch_); }

  /// all nq coordinates and rates at time()
  const model::VecX& q() const { return q_out_; }
  const model::VecX& v() const { return v_out_; }
  /// W at time(): the work of the inputs less the dampers' dissipation since the start [J]
  double work() const { return with_work_ && !driver_.state().empty() ? driver_.state()[model::ix(nx_ - 1)] : 0.0; }
  /// the law's state xi at time() (empty without a law or for a static one)
  const model::VecX& law_state() const { return xi_out_; }
  MechanismOdeStats stats() const { return stats_; }

  void rhs(double t, const double* x, double* dxdt) const override;
  void jacobian(double t, const double* x, double* jac, double* dfdt) const override;

 private:
  // plant::Stepper
  int size() const override { return nx_; }
  double stepper_time() const override { return stepper_->current_time(); }
  const double* stepper_state() const override { return stepper_->current_state(); }
  void step(double t_goal, bool stop) override;
  void interpolate(double t, double* x) override { stepper_->calc_state(t, x); }
  void restart(double t, const double* x) override {
    last_rhs_.forget();
    stepper_->initialize(x, t, stepper_->current_time_step());
  }
  /// the measure at x (0 where Newton cannot assemble there)
  double margin(const double* x) const override;
  double speed(const double* x) const override;
  std::string component_name(int i) const override;
  std::string describe() const override;

  /// q, v of all coordinates from x into q_, v_ (throws MechanismStateError).
  /// Newton starts from the last evaluation's dependent coordinates moved
  /// along the manifold to second order (the tangent rho dq_i and the
  /// curvature -Phi_d^-1 gamma(q, rho dq_i) / 2, where the mechanism has a
  /// cheap gamma: Mechanism::calc_velocity_product; the tangent alone
  /// otherwise), and again from the last
  /// accepted step's when that fails (a large trial step can leave the
  /// first start outside Newton's basin).
  void complete(const double* x) const;
  /// the measure complete() found
  mutable double measure_ = 0.0;

  const model::Mechanism& mechanism_;
  MechanismOdeOptions options_;
  std::unique_ptr<model::MechanismLaw> law_;
  int ni_, nq_, nc_;
  int ns_;          ///< the law's state size
  bool with_work_;  ///< W in the state (an input or dampers)
  int nx_;          ///< the state's size: 2 ni + ns, and W where there is work
  std::unique_ptr<model::MechanismData> data_;
  std::unique_ptr<DenseStepper> stepper_;
  // the evaluations' workspace (rhs is const for odeint, warm start is not)
  mutable model::VecX q_, v_, dq_, curvature_, u_, xi_, dxi_, reduced_force_, input_force_, x_probe_, f0_, f1_;
  mutable model::ReducedMechanismTerms terms_;
  mutable model::SmallLu mass_lu_;
  mutable MechanismOdeStats stats_;
  /// the data's factors of Phi_d are those of q_ (the last evaluation completed)
  mutable bool tangent_ready_ = false;
  mutable LastRhs last_rhs_;
  model::VecX anchor_;  ///< q at the last accepted step
  model::VecX q_out_, v_out_, xi_out_, x_;
  plant::RunWatch own_watch_;
};

}  // namespace fivebar::ode
