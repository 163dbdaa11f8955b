#pragma once
/// Sampled-data implementation of any controller: sample period Ts, zero-
/// order hold on the torque, the controller's state advanced by RK4 over each
/// period with the measurement held, and optional Gaussian noise on the
/// measured angles.
///
/// The plant sees a static controller (state size 0) whose torque is the
/// held value. Whoever runs the loop calls sample() at t_k = t0 + k Ts, after
/// advancing the plant exactly to t_k, and then restarts the plant (the
/// torque jumps there).

#include <random>

#include "controller/controller.hpp"

namespace fivebar::controller {

/// Longest input delay a sampled controller takes [sample periods].
inline constexpr int kMaxDelaySamples = 10000;

struct SamplingOptions {
  /// Ts, the sample period [s]; > 0
  double period = 1e-3;
  /// RK4 steps per period for the controller state (>= 1); 1 is the plain
  /// discretisation a real implementation would run
  int rk4_substeps = 1;
  /// standard deviation of the noise added to each measured angle [rad]; 0 = none
  double noise_std = 0.0;
  /// seed of the noise generator (runs are reproducible for a seed)
  unsigned seed = 1;
  /// input delay in whole sample periods (>= 0, <= kMaxDelaySamples): the
  /// torque held over [t_k, t_k+1) is the one computed at t_(k - delay); before
  /// the first of them arrives the torque computed at the first sample is held
  int delay = 0;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

class SampledController final : public Controller {
 public:
  SampledController(std::unique_ptr<Controller> inner, const SamplingOptions& options);
  SampledController(const SampledController& other);
  std::string name() const override { return inner_->name(); }
  bool time_invariant() const override { return true; }  // piecewise constant between samples
  Vec2 torque(double t, std::span<const double> xi, const Measurement& y) const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<SampledController>(*this); }

  /// The sample at t: noise added to y_true.q (and y_true.dq only passed
  /// through if the inner controller reads velocities), the inner state
  /// advanced from the previous sample with the previous measurement held,
  /// and the new torque held. The first call initialises the inner state.
  void sample(double t, const Measurement& y_true);
  /// The torque held since the last sample [N m].
  const Vec2& held_torque() const { return held_u_; }
  /// The inner controller's state after the last sample.
  const std::vector<double>& inner_state() const { return xi_; }
  const SamplingOptions& options() const { return options_; }
  const Controller& inner() const { return *inner_; }

 private:
  std::unique_ptr<Controller> inner_;
  SamplingOptions options_;
  std::vector<double> xi_;
  std::vector<double> k_[4];
  std::vector<double> stage_;
  Measurement last_y_;
  double last_t_ = 0.0;
  bool started_ = false;
  Vec2 held_u_ = Vec2::Zero();
  /// the torques computed at the last delay + 1 samples, a ring indexed by
  /// the sample count (sized once: sample() does not allocate)
  std::vector<Vec2> line_;
  long samples_ = 0;
  std::mt19937 rng_;
};

}  // namespace fivebar::controller
