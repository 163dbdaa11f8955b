#pragma once
/// The metrics of a run folded row by row (docs/validation.md, "Metrics"):
/// the runner feeds every row of both plants as it is produced, so memory
/// stays flat however long the run; tests feed synthetic rows to check that
/// each metric reads every component it should.

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include "model/cross_check.hpp"
#include "model/fault_injection.hpp"
#include "validation/controller_types.hpp"
#include "validation/runner.hpp"
#include "validation/scenario.hpp"

namespace fivebar::validation {

/// |a| wrapped to [0, pi]: the distance of two angles on the circle [rad].
inline double angle_gap(double a) { return std::abs(std::remainder(a, 2.0 * std::numbers::pi)); }

/// E_ref, the robot's own energy scale [J]: the work to lift every link by
/// its length against gravity plus the kinetic energy of every link, as a
/// point mass at its far end, turning at 1 rad/s:
/// sum_i m_i a_i (g0 + a_i / 2 * 1 s^-2). 4.14 J for Table I.
inline double energy_reference(const model::Parameters& p) {
  double e = 0.0;
  for (const model::Link& l : p.links) e += l.mass * l.length * (p.gravity + 0.5 * l.length);
  return e;
}

/// The energy balance over one output interval, from the rows before and
/// after it: the residual dE - dW of the interval relative to its own scale
/// E_ref + |E - E0| + |dE| + |dW|. A transient's large energy flow enlarges
/// only its own intervals' scale, not the rest of the run's.
inline double energy_interval_residual(double e_ref, double e0, double e_prev, double w_prev, double e, double w) {
  const double de = e - e_prev, dw = w - w_prev;
  return std::abs(de - dw) / (e_ref + std::abs(e - e0) + std::abs(de) + std::abs(dw));
}

/// Folds rows into Metrics. add_dae / add_ode take each plant's rows in
/// order; add_pair the k-th rows of both at one output time; add_replay the
/// k-th rows of the DAE and of the replay; finish completes the metrics
/// that need the plants' runs (step peaks, the last row).
class MetricsFold {
 public:
  /// `plants`: which plants' rows will come; the model cross-check reads
  /// the DAE's when it runs (its states are the ODE's to the disagreement
  /// limit, and it checks both plants' terms), else the ODE's.
  explicit MetricsFold(const Scenario& s, Plants plants = Plants::both)
      : s_(s),
        cross_rows_from_ode_(plants == Plants::ode_only),
        e_ref_(energy_reference(s.robot)),
        cross_(s.robot),
        cross_stride_(std::max(1L, static_cast<long>(std::ceil(s.t_end / s.output_dt / kCrossCheckRows)))) {
    // the metrics only the controller's type defines (the compensator's premises)
    if (const ControllerType* type = find_controller_type(s.controller.type); type && type->metrics) type_ = type->metrics(controller_scenario(s));
  }

  void add_dae(const Row& r) {
    balance(r, &dae_energy_, &m_.energy_balance_dae, &m_.energy_balance_residual_dae);
    const double phi = fault::on(fault::Fault::drift_metric_one_component) ? std::abs(r.phi(0)) : r.phi.norm();
    m_.max_constraint_drift_position = std::max(m_.max_constraint_drift_position, phi);
    m_.max_constraint_drift_velocity = std::max(m_.max_constraint_drift_velocity, r.dphi.norm());
    m_.peak_torque = std::max(m_.peak_torque, r.u.cwiseAbs().maxCoeff());
    m_.peak_velocity = std::max(m_.peak_velocity, r.dq.head<2>().norm());
    m_.min_singularity_margin = std::min(m_.min_singularity_margin, r.margin);
    settle(r, &dae_settled_);
    if (!cross_rows_from_ode_) cross_check(r, &dae_rows_);
    if (type_) type_->add_dae(r);
  }

  void add_ode(const Row& r) {
    balance(r, &ode_energy_, &m_.energy_balance_ode, &m_.energy_balance_residual_ode);
    ode_peak_torque_ = std::max(ode_peak_torque_, r.u.cwiseAbs().maxCoeff());
    ode_peak_velocity_ = std::max(ode_peak_velocity_, r.dq.head<2>().norm());
    m_.min_singularity_margin = std::min(m_.min_singularity_margin, r.margin);
    settle(r, &ode_settled_);
    if (cross_rows_from_ode_) cross_check(r, &ode_rows_);
  }

  /// The k-th rows of both plants (the same output time while both run).
  void add_pair(const Row& a, const Row& b) {
    for (int i = 0; i < 4; ++i) m_.max_model_disagreement_q = std::max(m_.max_model_disagreement_q, angle_gap(a.q(i) - b.q(i)));
    m_.max_model_disagreement_dq = std::max(m_.max_model_disagreement_dq, (a.dq - b.dq).cwiseAbs().maxCoeff());
    m_.max_torque_disagreement = std::max(m_.max_torque_disagreement, (a.u - b.u).cwiseAbs().maxCoeff());
  }

  /// The k-th rows of the DAE plant and of the replay.
  void add_replay(const Row& dae, const Row& replay) {
    double gap = m_.replay_disagreement_q.value_or(0.0);
    for (int i = 0; i < 4; ++i) gap = std::max(gap, angle_gap(replay.q(i) - dae.q(i)));
    m_.replay_disagreement_q = gap;
  }

  Metrics finish(const PlantRun& dae, const PlantRun& ode, bool complete) {
    m_.energy_reference = e_ref_;
    // the output rows can miss a transient shorter than output_dt; the steps do not
    m_.peak_velocity = std::max(m_.peak_velocity, dae.step_peaks.velocity);
    if (dae.row_count == 0) {
      // an ODE-only run: its own peaks
      m_.peak_torque = ode_peak_torque_;
      m_.peak_velocity = std::max(ode_peak_velocity_, ode.step_peaks.velocity);
    }
    const PlantRun& last = dae.row_count > 0 ? dae : ode;
    if (last.row_count > 0) m_.final_error = (last.last_q.head<2>() - s_.target).cwiseAbs().maxCoeff();
    if (complete) m_.settling_time_dae = dae_settled_, m_.settling_time_ode = ode_settled_;
    if (type_) type_->finish(dae, &m_);
    return m_;
  }

 private:
  /// the first row's energy, and the last row's energy and work
  struct EnergyTrace {
    std::optional<double> e0;
    double e = 0.0, w = 0.0;
  };

  void balance(const Row& r, EnergyTrace* tr, double* interval, double* whole) const {
    if (tr->e0) *interval = std::max(*interval, energy_interval_residual(e_ref_, *tr->e0, tr->e, tr->w, r.energy, r.work));
    else tr->e0 = r.energy;
    *whole = std::max(*whole, std::abs(r.energy - *tr->e0 - r.work));
    tr->e = r.energy, tr->w = r.work;
  }

  /// The model cross-check on every cross_stride_-th row (the first included).
  void cross_check(const Row& r, long* rows) {
    if ((*rows)++ % cross_stride_ != 0) return;
    const std::optional<double> mismatch = cross_.mismatch(r.q.head<2>(), r.dq.head<2>());
    if (!mismatch) return;
    m_.model_cross_check = std::max(m_.model_cross_check.value_or(0.0), *mismatch);
    ++m_.model_cross_check_rows;
  }

  void settle(const Row& r, std::optional<double>* since) const {
    if ((r.q.head<2>() - s_.target).cwiseAbs().maxCoeff() < s_.checks.settle_tolerance) {
      if (!*since) *since = r.t;
    } else {
      since->reset();
    }
  }

  const Scenario& s_;
  bool cross_rows_from_ode_;
  Metrics m_;
  std::unique_ptr<TypeMetrics> type_;
  double e_ref_;
  EnergyTrace dae_energy_, ode_energy_;
  std::optional<double> dae_settled_, ode_settled_;
  double ode_peak_torque_ = 0.0, ode_peak_velocity_ = 0.0;
  /// rows per plant the cross-check reads at most (about 6 us each)
  static constexpr double kCrossCheckRows = 64.0;
  model::ModelCrossCheck cross_;
  long cross_stride_;
  long dae_rows_ = 0, ode_rows_ = 0;
};


}  // namespace fivebar::validation
