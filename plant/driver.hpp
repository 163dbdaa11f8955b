#pragma once
/// The event logic every plant shares, written once: an integrator is a
/// plant::Stepper (one accepted step, dense output over it, its state, a
/// restart), and a plant::Driver takes it to each output time. After every
/// accepted step the driver
///   - stops `diverged` where the state became NaN or infinite,
///   - consults the run's RunWatch (interrupt, wall clock, step budget),
///   - checks the singularity margin at the step's end and, where it fell to
///     the threshold, locates the crossing by bisection on the dense output
///     (a crossing inside the last step but beyond the output time is kept
///     for the next call, which stops there without stepping),
///   - folds the step into the StepPeaks;
/// and it classifies a step the integrator could not take (StepFailure): a
/// `singular` stop inside the singular band (kSingularBand), a SolverError
/// elsewhere. It counts its wall time and accepted steps. A discrete
/// update (a sampled controller's sample) is the driver's too: it stops the
/// integrator exactly at each instant and calls the update there.
///
/// The five-bar's DAE plant (IDA, one step at a time) and ODE plant
/// (odeint's dense-output steppers) and the general plants of a mechanism
/// (MechanismDae, MechanismOde) are Steppers (docs/architecture.md).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "plant/plant.hpp"

namespace fivebar::plant {

/// A step the integrator could not take. The state stays at its last
/// accepted step. `solver_detail` is appended to the SolverError's message
/// after the flag (e.g. " (IDA's own message)"), `band_detail` to the
/// singular stop's reason after "the run reached the singular band".
class StepFailure : public std::runtime_error {
 public:
  StepFailure(std::string flag, std::string solver_detail, std::string band_detail = {})
      : std::runtime_error(flag + solver_detail),
        flag_(std::move(flag)),
        solver_detail_(std::move(solver_detail)),
        band_detail_(std::move(band_detail)) {}
  const std::string& flag() const { return flag_; }
  const std::string& solver_detail() const { return solver_detail_; }
  const std::string& band_detail() const { return band_detail_; }

 private:
  std::string flag_, solver_detail_, band_detail_;
};

/// What the driver needs of an integrator and of the states it produces.
class Stepper {
 public:
  virtual ~Stepper() = default;
  /// The state's length.
  virtual int size() const = 0;
  /// The integrator's own time: the end of its last accepted step, which
  /// may lie beyond the last output time.
  virtual double stepper_time() const = 0;
  /// The state at stepper_time().
  virtual const double* stepper_state() const = 0;
  /// One accepted step towards t_goal (> stepper_time()); with `stop`, not past
  /// t_goal. Throws StepFailure where no step can be taken, NonFiniteError
  /// where an evaluation gave NaN at a finite state; anything else it
  /// throws reaches the driver's caller.
  virtual void step(double t_goal, bool stop) = 0;
  /// The dense output at t within the last accepted step, into x.
  virtual void interpolate(double t, double* x) = 0;
  /// Continues from (t, x), t <= stepper_time() (a stop at t after a step beyond it).
  virtual void restart(double t, const double* x) = 0;
  /// The singularity margin of a state [-].
  virtual double margin(const double* x) const = 0;
  /// The speed StepPeaks records of a state (||(dq1, dq2)||, the actuated rates).
  virtual double speed(const double* x) const = 0;
  /// The name of state component i ("q3", "lambda1", "work").
  virtual std::string component_name(int i) const = 0;
  /// The integrator in messages: "DAE plant (ggl, rtol 1e-08)".
  virtual std::string describe() const = 0;
  /// Called after each accepted step that stays above the threshold (the
  /// automatic ODE stepper's stiffness watch).
  virtual void accepted() {}
};

/// How the driver judges a run.
struct DriverLimits {
  /// the smallest admissible singularity margin; negative: no singularity
  /// stop and no singular band (the margin is then never evaluated)
  double threshold = 0.0;
  long max_steps = 0;      ///< accepted steps per advance_to before a StepFailure
  std::string too_many_steps_flag = "TOO_MANY_STEPS";  ///< that failure's flag name
};

class Driver {
 public:
  /// The stepper is borrowed and must outlive the driver; it is not used
  /// before reset() (a plant may pass itself while it is being built).
  Driver(Stepper& stepper, DriverLimits limits) : stepper_(stepper), limits_(std::move(limits)) {}

  /// Starts the bookkeeping at the stepper's state, which the plant has just
  /// initialised at t0: the output state, the peaks, the counters.
  void reset(double t0) {
    x_.resize(static_cast<std::size_t>(stepper_.size()));
    scratch_.resize(x_.size());
    std::copy(stepper_.stepper_state(), stepper_.stepper_state() + x_.size(), x_.begin());
    t_ = t0;
    peaks_ = {};
    peaks_.add(stepper_.speed(x_.data()));
    pending_crossing_ = kNone;
    stopped_ = Status::ok;
    stop_cause_ = StopCause::none;
    stop_reason_.clear();
    steps_ = 0;
    wall_time_s_ = 0.0;
    t0_ = t0;
    next_update_ = 1;
  }

  /// A discrete update at t0 + k period, k >= 1 (t0 the time of the last
  /// reset): advance_to stops the integrator exactly at each instant up to
  /// its t and calls update(t_k) there (a sampled controller's sample, after
  /// which the plant restarts its stepper and calls restarted()). An
  /// instant within 1e-12 of t (relative) is taken at t.
  void set_discrete_update(double period, std::function<void(double)> update) {
    if (!(period > 0.0)) throw std::invalid_argument("Driver::set_discrete_update: the period must be > 0");
    period_ = period;
    update_ = std::move(update);
  }

  /// The plant restarted its stepper at time() (an input jump): a crossing
  /// found beyond time() in the old integration is forgotten, and the output
  /// state is the restarted one (a DAE's multipliers are made consistent
  /// with the new input).
  void restarted() {
    pending_crossing_ = kNone;
    take_stepper_state();
  }

  /// To t (>= time()); see the header comment. With stop_exactly the
  /// integrator does not step past t (or restarts there). After a stop
  /// (singular, diverged, stopped) it returns the same status again. Throws
  /// SolverError where a step fails outside the singular band.
  Status advance_to(double t, bool stop_exactly) {
    if (update_) {
      const double near = 1e-12 * std::max(1.0, t);
      while (stopped_ == Status::ok) {
        const double t_update = t0_ + static_cast<double>(next_update_) * period_;
        if (t_update > t + near) break;
        const bool at_t = std::abs(t_update - t) <= near;
        if (const Status s = advance_between_updates(at_t ? t : t_update, true); s != Status::ok) return s;
        update_(t_);
        ++next_update_;
        if (at_t) return Status::ok;
      }
    }
    return advance_between_updates(t, stop_exactly);
  }
  /// The output state at time() (the last finite one after a divergence).
  const std::vector<double>& state() const { return x_; }
  double time() const { return t_; }
  /// ok while it runs; else how it stopped
  Status status() const { return stopped_; }
  const std::string& stop_reason() const { return stop_reason_; }
  StopCause stop_cause() const { return stop_cause_; }
  void set_watch(const RunWatch* watch) { watch_ = watch; }
  long steps() const { return steps_; }
  const StepPeaks& step_peaks() const { return peaks_; }
  double wall_time_s() const { return wall_time_s_; }

 private:
  /// advance_to without the discrete updates.
  Status advance_between_updates(double t, bool stop_exactly) {
    if (stopped_ != Status::ok) return stopped_;
    if (!(t >= t_)) throw std::invalid_argument("advance_to: t must not be before time()");
    if (t == t_) return Status::ok;
    const auto start = std::chrono::steady_clock::now();
    struct Clock {
      Driver* d;
      std::chrono::steady_clock::time_point start;
      ~Clock() { d->wall_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }
    } clock{this, start};
    // the integrator may already be past t (it steps past output times): a
    // stop there is an interpolation to t and a restart at t
    const bool restart_after = stop_exactly && stepper_.stepper_time() >= t;
    double crossing = pending_crossing_;
    long steps_here = 0;
    while (std::isnan(crossing) && stepper_.stepper_time() < t) {
      const double t_before = stepper_.stepper_time();
      try {
        if (++steps_here > limits_.max_steps) {
          throw StepFailure(limits_.too_many_steps_flag, " (more than max_steps = " + std::to_string(limits_.max_steps) +
                                                              " steps before t = " + std::to_string(t) + ")");
        }
        stepper_.step(t, stop_exactly && !restart_after);
      } catch (const NonFiniteError& e) {
        return stop(Status::diverged, e.what());
      } catch (const StepFailure& e) {
        return failed(e, t);
      }
      ++steps_;
      const double* y = stepper_.stepper_state();
      if (const int bad = first_nonfinite(y, stepper_.size()); bad >= 0) {
        // an error test does not catch a NaN (its norm compares false); the
        // last output row given is the last finite one (x_ is untouched)
        return stop(Status::diverged, "the state component " + stepper_.component_name(bad) +
                                          " became non-finite in the step from t = " + std::to_string(t_before) + " s");
      }
      if (watch_) {
        if (const StopCause c = watch_->check(steps_); c != StopCause::none) {
          stop_cause_ = c;
          take_stepper_state();
          return stop(Status::stopped, describe_stop(c, t_, watch_->max_steps()));
        }
      }
      if (limits_.threshold >= 0.0 && stepper_.margin(y) <= limits_.threshold) {
        crossing = locate_crossing(std::max(t_before, t_), stepper_.stepper_time());
      } else {
        peaks_.add(stepper_.speed(y));
        stepper_.accepted();
      }
    }
    if (!std::isnan(crossing) && crossing <= t) {
      stepper_.interpolate(crossing, x_.data());
      t_ = crossing;
      return stop(Status::singular, "singularity margin fell to the threshold");
    }
    // a crossing beyond t, inside the last step, is reported by a later call
    pending_crossing_ = crossing;
    stepper_.interpolate(t, x_.data());
    t_ = t;
    if (restart_after || (stop_exactly && stepper_.stepper_time() > t)) {
      stepper_.restart(t, x_.data());
      restarted();  // the integration from t is new
    }
    return Status::ok;
  }

  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

  Status stop(Status s, std::string reason) {
    stopped_ = s;
    stop_reason_ = std::move(reason);
    return s;
  }
  void take_stepper_state() {
    std::copy(stepper_.stepper_state(), stepper_.stepper_state() + x_.size(), x_.begin());
    t_ = stepper_.stepper_time();
  }

  /// A step that could not be taken: singular inside the band, else a SolverError.
  Status failed(const StepFailure& e, double t) {
    const double margin = limits_.threshold >= 0.0 ? stepper_.margin(stepper_.stepper_state()) : 0.0;
    if (limits_.threshold >= 0.0 && margin < kSingularBand * limits_.threshold) {
      std::ostringstream why;
      why << e.flag() << " at t = " << stepper_.stepper_time() << " s with singularity margin " << margin << " (threshold "
          << limits_.threshold << "): the run reached the singular band" << e.band_detail();
      take_stepper_state();
      return stop(Status::singular, why.str());
    }
    std::ostringstream os;
    os << stepper_.describe() << " failed at t = " << stepper_.stepper_time() << " s on the way to " << t << " s: " << e.flag()
       << e.solver_detail();
    const double* y = stepper_.stepper_state();
    throw SolverError(os.str(), e.flag(), stepper_.stepper_time(), std::vector<double>(y, y + stepper_.size()));
  }

  /// The time in [a, b] where the margin of the dense output falls to the
  /// threshold (above it at a, not above at b), by bisection to a few ulps
  /// of t (as close as a solver's own root finder gets).
  double locate_crossing(double a, double b) {
    const double tol = 4.0 * std::numeric_limits<double>::epsilon() * std::max({std::abs(a), std::abs(b), b - a});
    for (int i = 0; i < 200 && b - a > tol; ++i) {
      const double mid = 0.5 * (a + b);
      stepper_.interpolate(mid, scratch_.data());
      (stepper_.margin(scratch_.data()) > limits_.threshold ? a : b) = mid;
    }
    return b;
  }

  Stepper& stepper_;
  DriverLimits limits_;
  std::vector<double> x_, scratch_;
  double t_ = 0.0;
  double pending_crossing_ = kNone;
  Status stopped_ = Status::ok;
  StopCause stop_cause_ = StopCause::none;
  std::string stop_reason_;
  const RunWatch* watch_ = nullptr;
  long steps_ = 0;
  StepPeaks peaks_;
  double wall_time_s_ = 0.0;
  double t0_ = 0.0;
  double period_ = 0.0;
  long next_update_ = 1;  ///< k of the next update's instant t0 + k period
  std::function<void(double)> update_;
};

/// What every plant on a driver shows of it. A plant derives from it and
/// from Stepper (Stepper first: the driver is given the plant itself).
class DrivenPlant {
 public:
  /// Current (output) time [s].
  double time() const { return driver_.time(); }
  /// Why the plant stopped (empty while it runs).
  const std::string& stop_reason() const { return driver_.stop_reason(); }
  /// What stopped it when advance_to returned stopped.
  StopCause stop_cause() const { return driver_.stop_cause(); }
  /// Peaks over the accepted steps since reset (StepPeaks).
  const StepPeaks& step_peaks() const { return driver_.step_peaks(); }

 protected:
  DrivenPlant(Stepper& stepper, DriverLimits limits) : driver_(stepper, std::move(limits)) {}
  Driver driver_;
};

}  // namespace fivebar::plant
