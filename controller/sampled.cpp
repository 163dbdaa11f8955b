#include "controller/sampled.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fivebar::controller {

void SamplingOptions::validate() const {
  if (!std::isfinite(period) || period <= 0.0) {
    throw std::invalid_argument("SamplingOptions::period = " + std::to_string(period) + ": must be > 0 [s]");
  }
  if (rk4_substeps < 1) {
    throw std::invalid_argument("SamplingOptions::rk4_substeps = " + std::to_string(rk4_substeps) + ": must be >= 1");
  }
  if (delay < 0 || delay > kMaxDelaySamples) {
    throw std::invalid_argument("SamplingOptions::delay = " + std::to_string(delay) + ": must be from 0 to " +
                                std::to_string(kMaxDelaySamples) + " sample periods");
  }
  if (!std::isfinite(noise_std) || noise_std < 0.0) {
    throw std::invalid_argument("SamplingOptions::noise_std = " + std::to_string(noise_std) + ": must be >= 0 [rad]");
  }
}

SampledController::SampledController(std::unique_ptr<Controller> inner, const SamplingOptions& options)
    : inner_(std::move(inner)), options_(options), rng_(options.seed) {
  if (!inner_) throw std::invalid_argument("SampledController: no inner controller");
  options_.validate();
  const auto n = static_cast<std::size_t>(inner_->state_size());
  xi_.assign(n, 0.0);
  for (auto& k : k_) k.assign(n, 0.0);
  stage_.assign(n, 0.0);
  line_.assign(static_cast<std::size_t>(options_.delay) + 1, Vec2::Zero());
}

SampledController::SampledController(const SampledController& other)
    : Controller(other),
      inner_(other.inner_->clone()),
      options_(other.options_),
      xi_(other.xi_),
      k_{other.k_[0], other.k_[1], other.k_[2], other.k_[3]},
      stage_(other.stage_),
      last_y_(other.last_y_),
      last_t_(other.last_t_),
      started_(other.started_),
      held_u_(other.held_u_),
      line_(other.line_),
      samples_(other.samples_),
      rng_(other.rng_) {}

Vec2 SampledController::torque(double /*t*/, std::span<const double> /*xi*/, const Measurement& /*y*/) const {
  return held_u_;
}

void SampledController::sample(double t, const Measurement& y_true) {
  Measurement y;
  y.q = y_true.q;
  if (options_.noise_std > 0.0) {
    std::normal_distribution<double> noise(0.0, options_.noise_std);
    y.q(0) += noise(rng_);
    y.q(1) += noise(rng_);
  }
  if (inner_->reads_velocity()) y.dq = y_true.dq;
  const std::size_t n = xi_.size();
  if (!started_) {
    inner_->initial_state(y, xi_);
    started_ = true;
  } else if (n > 0) {
    // classic RK4 over [last_t, t] with the previous measurement held (ZOH)
    const double h = (t - last_t_) / options_.rk4_substeps;
    for (int s = 0; s < options_.rk4_substeps; ++s) {
      const double ts = last_t_ + s * h;
      auto stage = [&](int i, double c, const std::vector<double>* prev) {
        for (std::size_t j = 0; j < n; ++j) stage_[j] = xi_[j] + (prev ? c * h * (*prev)[j] : 0.0);
        inner_->derivative(ts + c * h, stage_, last_y_, k_[i]);
      };
      stage(0, 0.0, nullptr);
      stage(1, 0.5, &k_[0]);
      stage(2, 0.5, &k_[1]);
      stage(3, 1.0, &k_[2]);
      for (std::size_t j = 0; j < n; ++j) xi_[j] += h / 6.0 * (k_[0][j] + 2.0 * k_[1][j] + 2.0 * k_[2][j] + k_[3][j]);
    }
  }
  last_y_ = y;
  last_t_ = t;
  const auto slots = static_cast<long>(line_.size());
  line_[static_cast<std::size_t>(samples_ % slots)] = inner_->torque(t, xi_, y);
  const long due = samples_ - options_.delay;  // the sample whose torque acts now
  held_u_ = line_[static_cast<std::size_t>(due < 0 ? 0 : due % slots)];
  ++samples_;
}

}  // namespace fivebar::controller
