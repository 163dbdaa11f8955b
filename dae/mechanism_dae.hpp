#pragma once
/// The constrained model of any Mechanism (model/mechanism.hpp) integrated
/// by IDA, by default in the stabilised index-2 form of Gear, Gupta and Leimkuhler
/// (docs/mechanisms.md, "The two plants of a mechanism"):
///
///   y = [ q (nq) | v (nq) | lambda (nc) | mu (nc) | xi | W ]
///     q' = v + Phi_q^T mu
///     M(q) v' + h(q, v) = B(q) u + Phi_q^T lambda
///     phi(q) = 0,   Phi_q v = 0
///     xi' = f(t, xi, q, v)   (the input law's own state, model::MechanismLaw;
///                            none for a static law)
///     W' = (B u) . v - dissipation   (the work for the energy balance,
///                                     model::calc_nonconservative_power)
///
/// W is there only when there is work to integrate (an input, or dampers):
/// a passive, undamped mechanism keeps E = E0 and its error test is not
/// changed by a component that stays zero (IDA's norm counts every entry).
///
/// the same formulation the five-bar's DAE plant runs as `ggl`. lambda and
/// mu are algebraic and left out of the error test. MechanismDaeOptions::
/// formulation selects index1 (mu gone, the constraint rows Phi_q v' +
/// gamma = 0) or index3 (mu gone, the constraint rows phi = 0, v out of the
/// error test as in the five-bar's index3). IDA builds its Jacobian
/// by differences of the residual (the mechanism gives no derivatives of M
/// and h); SUNDIALS' dense LU solves with it.
///
/// This is the general route, built for mechanisms without a closed form;
/// the five-bar's own DAE plant (dae_plant.hpp) stays its fast path. Both
/// run on plant::Driver (IDA one step at a time, stopped exactly at every
/// output time): the watch, a non-finite state, the step peaks and the
/// failures are handled as for the five-bar. The DAE holds the closure
/// through singular configurations (docs/mechanisms.md), so it has no
/// singularity stop: its driver's threshold is below any measure.

#include <exception>
#include <string>

#include "dae/options.hpp"
#include "dae/sundials.hpp"
#include "model/mechanism.hpp"
#include "plant/driver.hpp"

namespace fivebar::dae {

struct MechanismDaeOptions {
  double rtol = 1e-8;       ///< IDA's relative tolerance
  double atol = 1e-10;      ///< absolute tolerance of q and v
  long max_steps = 500000;  ///< accepted steps over the whole run (the plant's own watch; a watch set replaces it)
  /// ggl (the default: phi and Phi_q v held), index1 (Phi_q v' + gamma = 0:
  /// the closure drifts) or index3 (phi = 0 alone, v and lambda out of the
  /// error test); the same forms as the five-bar's DAE plant (docs/dae.md)
  Formulation formulation = Formulation::ggl;
};

/// Counters of one run.
struct MechanismDaeStats {
  long steps = 0;
  long residuals = 0;  ///< the difference Jacobians' included
  long jacobians = 0;
};

class MechanismDae final : private plant::Stepper, public plant::DrivenPlant {
 public:
  /// The mechanism is borrowed and must outlive the plant; the plant runs
  /// its own clone of the law (none: u = 0).
  MechanismDae(const model::Mechanism& mechanism, const MechanismDaeOptions& options, const model::MechanismLaw* law);
  /// A static law u(t, q, v) (an empty function: u = 0).
  MechanismDae(const model::Mechanism& mechanism, const MechanismDaeOptions& options, model::MechanismInput input = {});
  ~MechanismDae();
  MechanismDae(const MechanismDae&) = delete;
  MechanismDae& operator=(const MechanismDae&) = delete;

  /// Starts at (t0, q0, v0), which must be consistent: max |phi(q0)| and
  /// max |Phi_q v0| within 1e-9 (times max(1, max |Phi_q|) max(1, max |v0|));
  /// assemble() and complete_velocity() make them so. Throws
  /// std::invalid_argument otherwise. The start's accelerations and multipliers come from the
  /// acceleration-level system; the law's state starts at its
  /// initial_state(q0, v0).
  void reset(double t0, const model::VecX& q0, const model::VecX& v0);

  /// Integrates to t, stopping exactly there. Returns ok, or how the plant
  /// stopped: diverged (a non-finite state; time() stays at the last
  /// output), stopped (the watch: the step budget, an interrupt, the wall
  /// clock; at the step just taken). Throws plant::SolverError naming
  /// IDA's flag where IDA fails, and the input law's model::InputError.
  plant::Status advance_to(double t);
  /// The run's watch (null: the plant's own, with options.max_steps).
  /// Borrowed: it must outlive the plant's use of it.
  void set_watch(const plant::RunWatch* watch) { driver_.set_watch(watch ? watch : &own_watch_); }

  const model::VecX& q() const { return q_; }
  const model::VecX& v() const { return v_; }
  /// lambda at time(): the constraint forces' multipliers [N or N m]
  model::VecX lambda() const;
  /// W at time(): the work of the inputs less the dampers' dissipation since the start [J]
  double work() const;
  /// the law's state xi at time() (empty without a law or for a static one)
  const model::VecX& law_state() const { return xi_; }
  MechanismDaeStats stats() const;

  /// The residual F(t, y, y') (for IDA's callback; public for tests)
  void residual(double t, const double* y, const double* yp, double* r);
  /// For IDA's callback: the input law's model::InputError, or a
  /// plant::NonFiniteError, which the step rethrows once IDA has returned.
  void keep_input_error(std::exception_ptr e) { input_error_ = std::move(e); }

 private:
  // plant::Stepper
  int size() const override { return size_; }
  double stepper_time() const override { return ida_t_; }
  const double* stepper_state() const override { return N_VGetArrayPointer(ws_.y.get()); }
  void step(double t_goal, bool stop) override;
  void interpolate(double t, double* x) override;
  /// never called: every advance stops exactly at its time (throws std::logic_error)
  void restart(double t, const double* x) override;
  /// the measure at x (the driver, without a singularity stop here, never asks)
  double margin(const double* x) const override;
  double speed(const double* x) const override;
  std::string component_name(int i) const override;
  std::string describe() const override;

  void unpack(const double* y);
  /// GGL's mu, the second block of multipliers (ggl only)
  int mu_index() const { return 2 * nq_ + nc_; }
  int law_index() const { return 2 * nq_ + (ggl_ ? 2 : 1) * nc_; }
  int work_index() const { return law_index() + ns_; }
  /// [a; -lambda] from the acceleration-level system at (t, q, v) and the law's state xi
  model::VecX acceleration_level(double t, const model::VecX& q, const model::VecX& v, const model::VecX& xi);
  /// the first step IDA is given
  double first_step(double t0, const model::VecX& q0, const model::VecX& v0, const model::VecX& a0, const model::VecX& xi0,
                    const model::VecX& xi_rate0);

  const model::Mechanism& mechanism_;
  MechanismDaeOptions options_;
  std::unique_ptr<model::MechanismLaw> law_;
  std::unique_ptr<model::MechanismData> data_;
  int nq_, nc_;
  int ns_;          ///< the law's state size
  bool ggl_;        ///< the GGL form (mu in the state)
  bool with_work_;  ///< W in the state (an input or dampers)
  int size_;
  IdaWorkspace ws_;
  VectorPtr dense_;  ///< IDA's interpolant at a time, before it is copied out
  bool initialised_ = false;
  double ida_t_ = 0.0;     ///< IDA's own time
  std::exception_ptr input_error_;
  model::VecX q_, v_, u_, xi_, dxi_;
  std::unique_ptr<model::MechanismData> margin_data_;  ///< the measure's evaluations (margin() is const)
  mutable model::VecX margin_q_;
  plant::RunWatch own_watch_;
};

}  // namespace fivebar::dae
